# Makes fastddsgen 2.3's decoders refuse a bounded string (string<N>) that does not fit, instead
# of cutting it. The generated deserialize() reads every string<N> member into a std::string
# and assigns it to a fixed_string<N>, which keeps the first N characters, and only those up
# to an embedded NUL ("m_x = aux.c_str();"): a 70-character commander id whose first 64
# characters are an allowed one, or "allowed\0anything", would decode as the allowed id.
# After this step the decoder throws fastcdr's BadParamException for either, which
# imp::dds::GuardedPubSub turns into a dropped, counted sample (never a wrong value).
#
# Run by idl/CMakeLists.txt (and tests/fuzz) on each generated .cxx:
#   cmake -DFILE=<generated .cxx> -P bounded_strings.cmake
if(NOT DEFINED FILE OR NOT EXISTS "${FILE}")
  message(FATAL_ERROR "bounded_strings.cmake: FILE='${FILE}' is not a generated source")
endif()
file(READ "${FILE}" text)
# Only an assignment that starts its line: running this twice changes nothing more.
string(REGEX MATCHALL "\n *m_[A-Za-z0-9_]+ = aux\\.c_str\\(\\)" assignments "${text}")
string(REGEX REPLACE
  "\n( *)(m_[A-Za-z0-9_]+) = aux\\.c_str\\(\\);"
  "\n\\1if (aux.size() > decltype(\\2)::max_size || aux.find('\\\\0') != std::string::npos) { throw eprosima::fastcdr::exception::BadParamException(\"string longer than its bound, or with a NUL inside\"); } \\2 = aux.c_str();"
  text "${text}")
string(FIND "${text}" "fastcdr/exceptions/BadParamException.h" has_include)
if(has_include EQUAL -1 AND assignments)
  string(REPLACE "#include <fastcdr/Cdr.h>" "#include <fastcdr/Cdr.h>\n#include <fastcdr/exceptions/BadParamException.h>" text "${text}")
endif()
file(WRITE "${FILE}" "${text}")
list(LENGTH assignments n)
message(STATUS "bounded_strings: ${n} bounded string decoder(s) checked in ${FILE}")
