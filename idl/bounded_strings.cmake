# Makes fastddsgen 2.3's generated code hold the contract's bounds (idl/imp.idl says why):
# 1. A bounded string (string<N>) that does not fit is refused, not cut. The generated
#    deserialize() reads every string<N> member into a std::string and assigns it to a
#    fixed_string<N>, which keeps the first N characters, and only those up to an embedded NUL
#    ("m_x = aux.c_str();"): a 70-character commander id whose first 64 characters are an
#    allowed one, or "allowed\0anything", would decode as the allowed id. After this step the
#    decoder throws fastcdr's BadParamException for either, which imp::dds::GuardedPubSub turns
#    into a dropped, counted sample (never a wrong value). The same for each string of a
#    sequence of bounded strings ("item = s.c_str();").
# 2. A sequence of bounded strings (sequence<string<N>, M>) refuses a count over M before the
#    vector is sized from it: the generated reader resizes first (a 33-byte sample asked for
#    44 GB). M is read from the IDL; a sequence reader left unguarded fails the build.
# 3. A string<N> with N > 255 becomes an imp::msg::bounded_text<N> (a std::string that knows
#    its bound, idl/include/imp/msg/bounded_text.hpp) instead of a fixed_string<N>, which holds
#    N + 1 bytes inline in every object.
#
# Run by idl/CMakeLists.txt (and tests/fuzz) on each generated .cxx, next to its .h:
#   cmake -DFILE=<generated .cxx> -DIDL=<its .idl> -P bounded_strings.cmake
# Running it twice changes nothing more.
if(NOT DEFINED FILE OR NOT EXISTS "${FILE}")
  message(FATAL_ERROR "bounded_strings.cmake: FILE='${FILE}' is not a generated source")
endif()
if(NOT DEFINED IDL OR NOT EXISTS "${IDL}")
  message(FATAL_ERROR "bounded_strings.cmake: IDL='${IDL}' is not the IDL file of ${FILE}")
endif()
string(REGEX REPLACE "\\.cxx$" ".h" HEADER "${FILE}")
if(NOT EXISTS "${HEADER}")
  message(FATAL_ERROR "bounded_strings.cmake: no generated header ${HEADER} next to ${FILE}")
endif()
set(refuse "throw eprosima::fastcdr::exception::BadParamException(\"string longer than its bound, or with a NUL inside\")")

# 3, in the header and the source: long bounded strings held as bounded_text<N>.
set(long_bound "([1-9][0-9][0-9][0-9]+|[3-9][0-9][0-9]|2[6-9][0-9]|25[6-9])")
foreach(path "${HEADER}" "${FILE}")
  file(READ "${path}" text)
  string(REGEX REPLACE "eprosima::fastrtps::fixed_string<${long_bound}>" "imp::msg::bounded_text<\\1>" text "${text}")
  if(path STREQUAL HEADER)
    string(FIND "${text}" "imp/msg/bounded_text.hpp" has_include)
    if(has_include EQUAL -1)
      string(REPLACE "#include <fastrtps/utils/fixed_size_string.hpp>"
        "#include <fastrtps/utils/fixed_size_string.hpp>\n#include <imp/msg/bounded_text.hpp>" text "${text}")
    endif()
  endif()
  file(WRITE "${path}" "${text}")
endforeach()

file(READ "${FILE}" text)
# 1. Only an assignment that starts its line.
string(REGEX MATCHALL "\n *m_[A-Za-z0-9_]+ = aux\\.c_str\\(\\)" assignments "${text}")
string(REGEX REPLACE
  "\n( *)(m_[A-Za-z0-9_]+) = aux\\.c_str\\(\\);"
  "\n\\1if (aux.size() > decltype(\\2)::max_size || aux.find('\\\\0') != std::string::npos) { ${refuse}; } \\2 = aux.c_str();"
  text "${text}")
string(REGEX MATCHALL "\n *item = s\\.c_str\\(\\)" items "${text}")
string(REGEX REPLACE
  "\n( *)item = s\\.c_str\\(\\);"
  "\n\\1if (s.size() > std::decay_t<decltype(item)>::max_size || s.find('\\\\0') != std::string::npos) { ${refuse}; } item = s.c_str();"
  text "${text}")

# 2. Each sequence<string<N>, M> member of the IDL: its count checked before the resize.
file(READ "${IDL}" idl_text)
# (no ";" in the match: it would split the list)
string(REGEX MATCHALL "sequence<[ ]*string<[0-9]+>[ ]*,[ ]*[0-9]+[ ]*>[ ]+[A-Za-z0-9_]+" sequences "${idl_text}")
set(guarded 0)
foreach(decl IN LISTS sequences)
  string(REGEX REPLACE "sequence<[ ]*string<[0-9]+>[ ]*,[ ]*([0-9]+)[ ]*>[ ]+([A-Za-z0-9_]+)" "\\1;\\2" parts "${decl}")
  list(GET parts 0 bound)
  list(GET parts 1 member)
  string(REGEX REPLACE
    "\n( *)m_${member}\\.resize\\(sequence_size\\);"
    "\n\\1if (sequence_size > ${bound}u) { throw eprosima::fastcdr::exception::BadParamException(\"sequence longer than its bound\"); } m_${member}.resize(sequence_size);"
    text "${text}")
  math(EXPR guarded "${guarded} + 1")
endforeach()
# 4. Each other sequence<T, N> member: read by imp::msg::read_bounded (idl/include/imp/msg/
#    bounded_read.hpp), which refuses a count over N before Fast CDR sizes the vector. A name
#    used with two bounds in one IDL file cannot be told apart here: the build fails.
string(REGEX MATCHALL "sequence<[ ]*[A-Za-z_][A-Za-z0-9_:]*[ ]*,[ ]*[0-9]+[ ]*>[ ]+[A-Za-z0-9_]+" bounded "${idl_text}")
set(bounded_names)
foreach(decl IN LISTS bounded)
  string(REGEX REPLACE "sequence<[ ]*([A-Za-z_][A-Za-z0-9_:]*)[ ]*,[ ]*([0-9]+)[ ]*>[ ]+([A-Za-z0-9_]+)" "\\1;\\2;\\3" parts "${decl}")
  list(GET parts 1 bound)
  list(GET parts 2 member)
  if(DEFINED bound_of_${member} AND NOT bound_of_${member} EQUAL bound)
    message(FATAL_ERROR "bounded_strings.cmake: ${IDL} bounds '${member}' by ${bound_of_${member}} and by ${bound}: give one of them another name")
  endif()
  set(bound_of_${member} ${bound})
  list(APPEND bounded_names ${member})
endforeach()
list(REMOVE_DUPLICATES bounded_names)
foreach(member IN LISTS bounded_names)
  string(REGEX REPLACE "\n( *)dcdr >> m_${member};" "\n\\1imp::msg::read_bounded(dcdr, m_${member}, ${bound_of_${member}}u);" text "${text}")
endforeach()
string(REGEX MATCHALL "read_bounded\\(dcdr, m_" reads "${text}")
list(LENGTH reads read_bounded)
if(bounded_names)
  string(FIND "${text}" "imp/msg/bounded_read.hpp" has_read_include)
  if(has_read_include EQUAL -1)
    string(REPLACE "#include <fastcdr/Cdr.h>" "#include <fastcdr/Cdr.h>\n#include <imp/msg/bounded_read.hpp>" text "${text}")
  endif()
endif()

# Every resize from a count on the wire must now be guarded (a new kind of member would not be).
string(REGEX MATCHALL "\n *m_[A-Za-z0-9_]+\\.resize\\(sequence_size\\);" unguarded "${text}")
if(unguarded)
  message(FATAL_ERROR "bounded_strings.cmake: ${FILE} sizes a sequence from the wire without a bound check:${unguarded}\n"
    "(only sequence<string<N>, M> members of ${IDL} are guarded; bound the member in the IDL)")
endif()

string(FIND "${text}" "fastcdr/exceptions/BadParamException.h" has_include)
if(has_include EQUAL -1 AND (assignments OR items OR sequences))
  string(REPLACE "#include <fastcdr/Cdr.h>" "#include <fastcdr/Cdr.h>\n#include <fastcdr/exceptions/BadParamException.h>" text "${text}")
endif()
file(WRITE "${FILE}" "${text}")
list(LENGTH assignments n)
list(LENGTH items n_items)
message(STATUS "bounded_strings: ${n} bounded string decoder(s), ${n_items} in sequences, ${guarded} string sequence count(s), ${read_bounded} sequence read(s) checked in ${FILE}")
