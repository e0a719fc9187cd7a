# The bridge's logic, one test per safety rule, against a fake ArmDriver (fake_arm.hpp).
imp_add_test(arm_bridge_test
  SOURCES lifecycle_test.cpp
          limits_test.cpp
          watchdog_test.cpp
          stop_test.cpp
          command_gate_test.cpp
          config_test.cpp
          controllers_test.cpp
  LIBS imp::arm_bridge)
target_include_directories(arm_bridge_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# Integration with the real codec and serial port against the emulator on a pty (no DDS).
if(TARGET imp_arm_emulator AND TARGET imp_dynamixel)
  add_executable(arm_bridge_emulator_test emulator_bridge_test.cpp)
  target_link_libraries(arm_bridge_emulator_test PRIVATE imp::arm_bridge imp::dynamixel
                        imp::arm_emulator imp_test_support GTest::gtest_main)
  target_include_directories(arm_bridge_emulator_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  imp_set_warnings(arm_bridge_emulator_test)
  gtest_discover_tests(arm_bridge_emulator_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES TIMEOUT 60 LABELS integration)
endif()

# The live contract end to end: imp-arm-bridge (kill -9, e-stop latency, SIGTERM) on the
# emulator, imp-physics --role live watched by `imp live`; loopback DDS.
if(TARGET imp_arm_emulator AND TARGET imp-arm-bridge)
  add_executable(arm_bridge_live_test live_dds_test.cpp)
  target_link_libraries(arm_bridge_live_test PRIVATE imp::arm_bridge imp::arm_emulator imp::dds
                        imp::idl imp_test_support GTest::gtest_main)
  target_include_directories(arm_bridge_live_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(arm_bridge_live_test PRIVATE
    IMP_ARM_BRIDGE_PATH="$<TARGET_FILE:imp-arm-bridge>" IMP_PHYSICS_PATH="$<TARGET_FILE:imp-physics>"
    IMP_CLI_PATH="$<TARGET_FILE:imp>")
  add_dependencies(arm_bridge_live_test imp-arm-bridge imp-physics imp)
  imp_set_warnings(arm_bridge_live_test)
  gtest_discover_tests(arm_bridge_live_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES TIMEOUT 90 LABELS integration)
endif()

# imp-physics' live arm under the bridge logic (real Bullet physics, no DDS).
if(TARGET imp_physics_live)
  add_executable(arm_bridge_live_arm_test live_arm_test.cpp)
  target_link_libraries(arm_bridge_live_arm_test PRIVATE imp::physics_live imp::arm_bridge
                        imp_test_support GTest::gtest_main)
  target_include_directories(arm_bridge_live_arm_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  imp_set_warnings(arm_bridge_live_arm_test)
  gtest_discover_tests(arm_bridge_live_arm_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

# Episodes on the arm (imp-arm-bridge --worker's logic) against the live arm, in real time.
if(TARGET imp_physics_live AND TARGET imp_arm_bridge_worker)
  add_executable(arm_bridge_worker_test ../worker/hardware_episodes_test.cpp)
  target_link_libraries(arm_bridge_worker_test PRIVATE imp::arm_bridge_worker imp::physics_live
                        imp_test_support GTest::gtest_main)
  imp_set_warnings(arm_bridge_worker_test)
  gtest_discover_tests(arm_bridge_worker_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES TIMEOUT 60)
endif()
