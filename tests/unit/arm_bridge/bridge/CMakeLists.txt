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
