# The IDL contract, compiled by fastddsgen at build time into one library (imp::idl).
# The generated sources live in the build tree only. Without -typeobject: fastddsgen 2.3's
# type-object code re-registers every type in the constructor of every message struct (78% of
# the learner's instructions per episode, measured with callgrind), and Fast DDS's lazily built
# TypeObjectFactory raced discovery threads (SIGSEGV in imp ps). Nothing here needs type
# objects: no content filters, no dynamic types; peers match by type name.
find_program(FASTDDSGEN fastddsgen REQUIRED)

# Every *.idl here is one part of the contract: imp.idl (episodes, services, logs) and, when
# present, live.idl (the arm's live topics). Each file is compiled on its own.
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated/imp/msg)
set(IMP_IDL_SOURCES)
foreach(name imp live)
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  if(NOT EXISTS ${idl})
    continue()
  endif()
  set(out ${gen}/${name}.cxx ${gen}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${out} ${gen}/${name}.h ${gen}/${name}PubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
    COMMAND ${FASTDDSGEN} -replace -d ${gen} ${idl}
    # Decoders refuse what does not fit instead of cutting it; long strings are held as
    # imp::msg::bounded_text<N> (see the script).
    COMMAND ${CMAKE_COMMAND} -DFILE=${gen}/${name}.cxx -DIDL=${idl} -P ${CMAKE_CURRENT_SOURCE_DIR}/bounded_strings.cmake
    DEPENDS ${idl} ${CMAKE_CURRENT_SOURCE_DIR}/bounded_strings.cmake
    COMMENT "fastddsgen: generating the imp::msg types from ${name}.idl"
    VERBATIM)
  list(APPEND IMP_IDL_SOURCES ${out})
endforeach()

add_library(imp_idl ${IMP_IDL_SOURCES})
add_library(imp::idl ALIAS imp_idl)
# Generated code: compiled without our warning flags, included as a system directory.
target_include_directories(imp_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated
  ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_idl PUBLIC fastrtps fastcdr)

# ROS 2 message types (idl/ros2/): generated with fastddsgen -typeros2, in a library of their own.
add_subdirectory(ros2)
