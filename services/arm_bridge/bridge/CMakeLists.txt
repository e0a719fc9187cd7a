# imp::arm_bridge — the bridge's logic above the ArmDriver seam: lifecycle, safety, the two
# controllers, the fixed-rate loop, the configuration file. No DDS, no serial port.
add_library(imp_arm_bridge
  src/bridge_config.cpp
  src/servo_gains.cpp
  src/controllers.cpp
  src/arm_bridge.cpp
  src/fixed_rate_loop.cpp
  src/trajectory_run.cpp
)
add_library(imp::arm_bridge ALIAS imp_arm_bridge)
target_include_directories(imp_arm_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_arm_bridge PUBLIC imp::arm_driver imp::common)
imp_set_warnings(imp_arm_bridge)

# The live contract's DDS glue, shared with imp-physics' live role (same topics, types, QoS).
# With it, the --ros2 option (ros2_joint_states: sensor_msgs/JointState on rt/joint_states).
add_library(imp_arm_bridge_live src/live_node.cpp src/ros2_joint_states.cpp)
add_library(imp::arm_bridge_live ALIAS imp_arm_bridge_live)
target_link_libraries(imp_arm_bridge_live PUBLIC imp::arm_bridge imp::dds imp::idl imp::ros2)
imp_set_warnings(imp_arm_bridge_live)

# imp-arm-bridge: the servos through imp::dynamixel (present when that layer is built).
if(TARGET imp_dynamixel)
  add_executable(imp-arm-bridge src/main.cpp src/worker_mode.cpp)
  target_link_libraries(imp-arm-bridge PRIVATE imp::arm_bridge_live imp::dynamixel
                        imp::arm_bridge_worker imp::physics_worker_dds)
  imp_set_warnings(imp-arm-bridge)
endif()
