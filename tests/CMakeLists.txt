find_package(GTest REQUIRED)
include(GoogleTest)

# imp_add_test(<name> SOURCES ... LIBS ...): one gtest executable, its tests registered in ctest.
function(imp_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} imp_test_support GTest::gtest_main)
  imp_set_warnings(${name})
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES ENVIRONMENT "IMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_library(imp_test_support INTERFACE)
target_include_directories(imp_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(imp_test_support INTERFACE
  IMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IMP_TEST_ASSETS="${CMAKE_CURRENT_SOURCE_DIR}/assets")

imp_add_test(common_test
  SOURCES unit/common/json_config_test.cpp
          unit/common/json_limits_test.cpp
          unit/common/printable_test.cpp
          unit/common/teardown_watchdog_test.cpp
          unit/common/cpu_scheduling_test.cpp
  LIBS imp::common)

# Mutated project files through every JSON reader: only ConfigError, never a crash.
imp_add_test(json_mutation_test
  SOURCES unit/common/json_mutation_test.cpp
  LIBS imp::learner)

imp_add_test(generator_test
  SOURCES unit/generator/lemniscate_test.cpp
          unit/generator/random_trajectory_test.cpp
          unit/generator/force_signal_test.cpp
          unit/generator/trajectory_spec_test.cpp
          unit/generator/frequency_modulation_test.cpp
  LIBS imp::generator)

imp_add_test(physics_test
  SOURCES unit/physics/scene_test.cpp
          unit/physics/pendulum_test.cpp
          unit/physics/controller_test.cpp
          unit/physics/episode_test.cpp
          unit/physics/work_queue_test.cpp
          unit/physics/result_batcher_test.cpp
          unit/physics/speculation_chains_test.cpp
  LIBS imp::physics imp::physics_worker)

imp_add_test(learner_test
  SOURCES unit/learner/nlopt_optimizer_test.cpp
          unit/learner/dhc_test.cpp
          unit/learner/experiment_test.cpp
          unit/learner/function_fit_test.cpp
          unit/learner/dispatcher_test.cpp
          unit/learner/best_verifier_test.cpp
          unit/learner/learning_run_test.cpp
          unit/learner/run_files_test.cpp
          unit/learner/independent_runs_test.cpp
          unit/learner/ordered_ids_test.cpp
  LIBS imp::learner)

# The viewer (docs/viewer.md) and ROS 2 JointState (docs/ros2.md).
if(TARGET imp::viewer)
  imp_add_test(viewer_test
    SOURCES unit/viewer/arm_kinematics_test.cpp
            unit/viewer/foxglove_protocol_test.cpp
            unit/viewer/ros2_joint_state_test.cpp
    LIBS imp::viewer imp::physics imp::ros2)
endif()

imp_add_test(policy_test
  SOURCES unit/policy/network_test.cpp
          unit/policy/oscillation_estimator_test.cpp
  LIBS imp::policy)

imp_add_test(logger_test
  SOURCES unit/logger/recording_test.cpp
          unit/logger/status_table_test.cpp
          unit/logger/status_board_clock_test.cpp
          unit/logger/log_gaps_test.cpp
          unit/logger/sample_losses_test.cpp
  LIBS imp::logger)

# The MCAP recording (docs/logger.md): writer, scanning reader, rotation, CDR of the types.
imp_add_test(mcap_test
  SOURCES unit/logger/mcap_test.cpp
  LIBS imp::logger)

imp_add_test(cli_test
  SOURCES unit/cli/episode_command_test.cpp
          unit/cli/learn_command_test.cpp
          unit/cli/input_limits_cli_test.cpp
  LIBS imp::physics)
target_compile_definitions(cli_test PRIVATE IMP_CLI_PATH="$<TARGET_FILE:imp>")
add_dependencies(cli_test imp)

# The DDS layer's network settings: interfaces, peers, discovery server, partitions per domain.
imp_add_test(dds_network_test
  SOURCES unit/common/dds_network_test.cpp
  LIBS imp::dds)

# The options every service shares: --config files bounded and checked (no participant).
imp_add_test(service_options_test
  SOURCES unit/common/service_options_test.cpp
  LIBS imp::dds)

# The content filter on requests' worker_id and results' learner_id (a real Fast DDS reader).
imp_add_test(leading_string_filter_test
  SOURCES unit/common/leading_string_filter_test.cpp
  LIBS imp::dds)

# A writer's matched readers, by participant: the learner's half of the worker handshake.
imp_add_test(writer_matches_test
  SOURCES unit/common/writer_matches_test.cpp
  LIBS imp::dds)

# The contract's size bounds, enforced by GuardedPubSub on every sample read.
imp_add_test(contract_bounds_test
  SOURCES unit/common/contract_bounds_test.cpp
          unit/common/idl_bounds_test.cpp
  LIBS imp::dds)

# imp ps: discovery completeness, printable strings, --json (no DDS).
imp_add_test(ps_logic_test
  SOURCES unit/logger/ps_discovery_test.cpp
  LIBS imp::logger)

# imp plot on paths with quotes and shell syntax (the real binary).
imp_add_test(plot_command_test
  SOURCES unit/cli/plot_command_test.cpp
  LIBS imp::common)
target_compile_definitions(plot_command_test PRIVATE IMP_CLI_PATH="$<TARGET_FILE:imp>")
add_dependencies(plot_command_test imp)

# imp-link-emulator's delay line, loss and options (tools/netns/link_emulation.hpp, no sockets).
imp_add_test(link_emulator_test
  SOURCES unit/netns/link_emulator_test.cpp
  LIBS imp::link_emulation)

# libFuzzer targets (tests/fuzz, a clang project of its own): 10 s per target after the build
# into <build>/fuzz; skipped with the reason (exit 77) when clang or libFuzzer is missing. In
# ctest only the IDL readers and the Dynamixel parser (the JSON readers' sanitized build is the
# long one: `tests/fuzz/run.sh` runs all three).
option(IMP_FUZZ_TESTS "Build and run the libFuzzer targets for 10 s each in ctest" ON)
if(IMP_FUZZ_TESTS)
  add_test(NAME fuzz_bounded COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh 10)
  set_tests_properties(fuzz_bounded PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 2400 LABELS fuzz
    ENVIRONMENT "IMP_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz;IMP_FUZZ_TARGETS=fuzz_idl_readers fuzz_dynamixel_parser")
endif()

# Mutations of the shipped scenes, trajectories and experiments through imp episode and imp
# learn, and of short runs' checkpoints through imp learn --resume (tests/fuzz/mutate_inputs.py;
# seeded: the same 1200 documents every run, ~35 s): every run ends with a documented exit
# code, never a signal, an abort or a hang.
add_test(NAME fuzz.mutated_inputs
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/mutate_inputs.py --imp $<TARGET_FILE:imp>
          --count 300 --seed 1)
set_tests_properties(fuzz.mutated_inputs PROPERTIES TIMEOUT 600 LABELS fuzz)

# README.md's result tables against the runs that produce them (tools/readme_results.py: seven
# embedded imp learn runs, about 45 s): a README number that the code no longer gives fails.
add_test(NAME docs.readme_results
  COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/readme_results.py --imp $<TARGET_FILE:imp>)
set_tests_properties(docs.readme_results PROPERTIES TIMEOUT 600 LABELS docs)

# Suites owned by their own folders (each has a CMakeLists.txt of its own).
foreach(suite unit/arm_bridge/dynamixel unit/arm_bridge/bridge unit/science security)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    add_subdirectory(${suite})
  endif()
endforeach()

add_subdirectory(integration)
add_subdirectory(integration/scripts)

if(IMP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()


# Users' conventions, episode plots, URDF import (tests/unit/cli/CMakeLists.txt).
add_subdirectory(unit/cli)
