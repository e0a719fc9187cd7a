# The IDL contract, compiled by fastddsgen at build time into one library (imp::idl).
# The generated sources live in the build tree only; -typeobject is needed for content filters.
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(IMP_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/imp.idl)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated/imp/msg)
set(IMP_IDL_SOURCES ${gen}/imp.cxx ${gen}/impPubSubTypes.cxx ${gen}/impTypeObject.cxx)

add_custom_command(
  OUTPUT ${IMP_IDL_SOURCES} ${gen}/imp.h ${gen}/impPubSubTypes.h ${gen}/impTypeObject.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${FASTDDSGEN} -typeobject -replace -d ${gen} ${IMP_IDL_FILES}
  DEPENDS ${IMP_IDL_FILES}
  COMMENT "fastddsgen: generating the imp::msg types from imp.idl"
  VERBATIM)

add_library(imp_idl ${IMP_IDL_SOURCES})
add_library(imp::idl ALIAS imp_idl)
# Generated code: compiled without our warning flags, included as a system directory.
target_include_directories(imp_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(imp_idl PUBLIC fastrtps fastcdr)
