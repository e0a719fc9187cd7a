# Integration tests: real services as subprocesses, DDS on loopback only (NETWORK-RULES.md).
# Each test uses its own DDS domain so that concurrent runs do not see each other.
find_package(GTest REQUIRED)
include(GoogleTest)

# imp_add_integration_test(<name> SOURCES ... LIBS ... [TIMEOUT seconds]): one gtest executable;
# its tests are registered in ctest with the label "integration" and TIMEOUT (default 120 s).
function(imp_add_integration_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} imp_test_support GTest::gtest_main)
  imp_set_warnings(${name})
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS integration)
endfunction()

imp_add_integration_test(logger_integration_test
  SOURCES logger_test.cpp
  LIBS imp::dds imp::logger
  TIMEOUT 60)
target_compile_definitions(logger_integration_test PRIVATE
  IMP_LOGGER_PATH="$<TARGET_FILE:imp-logger>" IMP_CLI_PATH="$<TARGET_FILE:imp>")
add_dependencies(logger_integration_test imp-logger imp)

imp_add_integration_test(worker_integration_test
  SOURCES worker_test.cpp
  LIBS imp::dds imp::learner imp::generator
  TIMEOUT 90)
target_compile_definitions(worker_integration_test PRIVATE
  IMP_PHYSICS_PATH="$<TARGET_FILE:imp-physics>")
add_dependencies(worker_integration_test imp-physics)
