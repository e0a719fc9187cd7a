# imp::arm_bridge_worker — episodes on the arm for learners (imp-arm-bridge --worker): the
# scene check, homing, the real-time episode through run_trajectory and its summary with the
# simulator's SummaryAccumulator. No DDS (the bridge's main wires it to physics::WorkerNode).
add_library(imp_arm_bridge_worker src/scene_check.cpp src/hardware_episodes.cpp)
add_library(imp::arm_bridge_worker ALIAS imp_arm_bridge_worker)
target_include_directories(imp_arm_bridge_worker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_arm_bridge_worker PUBLIC imp::arm_bridge imp::physics_worker)
imp_set_warnings(imp_arm_bridge_worker)
