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
