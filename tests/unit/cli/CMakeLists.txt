# Tests of the CLI added for issue 9 item 4 (registered by tests/CMakeLists.txt; imp_add_test
# is defined there).
# Users' conventions: --domain / $IMP_DOMAIN / $ROS_DOMAIN_ID and --version in every program
# (real processes: imp-generator found by imp ps on a loopback domain of its own).
find_package(Git QUIET)
imp_add_test(conventions_test
  SOURCES conventions_test.cpp
  LIBS imp::dds imp::version)
target_compile_definitions(conventions_test PRIVATE
  IMP_CLI_PATH="$<TARGET_FILE:imp>"
  IMP_GENERATOR_PATH="$<TARGET_FILE:imp-generator>"
  IMP_PHYSICS_PATH="$<TARGET_FILE:imp-physics>"
  IMP_LEARNER_PATH="$<TARGET_FILE:imp-learner>"
  IMP_LOGGER_PATH="$<TARGET_FILE:imp-logger>"
  IMP_ARM_EMULATOR_PATH="$<TARGET_FILE:imp-arm-emulator>"
  IMP_CMAKE_COMMAND="${CMAKE_COMMAND}"
  IMP_GIT_EXECUTABLE="${GIT_EXECUTABLE}")
add_dependencies(conventions_test imp imp-generator imp-physics imp-learner imp-logger
                 imp-arm-emulator)
# Executables of other parts (IMP_<NAME>_PATH, e.g. IMP_ARM_BRIDGE_PATH for imp-arm-bridge), when
# their target exists. No build dependency on them (building conventions_test alone would
# build the viewer): the test checks each one that is built and names those that are not.
foreach(exe imp-arm-bridge imp-study imp-viewer imp-arm-state-dump imp-ros2-probe)
  if(TARGET ${exe})
    string(TOUPPER "${exe}" define)
    string(REPLACE "-" "_" define "${define}")
    string(REGEX REPLACE "^IMP_" "" define "${define}")
    target_compile_definitions(conventions_test PRIVATE
      IMP_${define}_PATH="$<TARGET_FILE:${exe}>")
  endif()
endforeach()

# URDF import: the shipped scenes' arms as URDF (tests/assets/urdf/), errors, and episodes of
# the imported scenes through the real imp binary.
imp_add_test(urdf_import_test
  SOURCES urdf_import_test.cpp
  LIBS imp::urdf_import)
target_compile_definitions(urdf_import_test PRIVATE IMP_CLI_PATH="$<TARGET_FILE:imp>")
add_dependencies(urdf_import_test imp)

# imp episode --plot: a valid PNG from the real binary, and the script's columns.
imp_add_test(episode_plot_test
  SOURCES episode_plot_test.cpp
  LIBS imp::cli)
target_compile_definitions(episode_plot_test PRIVATE IMP_CLI_PATH="$<TARGET_FILE:imp>")
add_dependencies(episode_plot_test imp)
