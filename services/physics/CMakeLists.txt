add_library(imp_physics
  src/scene.cpp
  src/scene_file.cpp
  src/impedance.cpp
  src/joint_servo.cpp
  src/interaction.cpp
  src/physics_world.cpp
  src/episode.cpp
  src/episode_summary.cpp
  src/episode_io.cpp
)
add_library(imp::physics ALIAS imp_physics)
target_include_directories(imp_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_physics
  PUBLIC imp::common imp::generator Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::BULLET)
imp_set_warnings(imp_physics)

# The episode worker's logic (no DDS): what imp-physics runs for each request.
add_library(imp_physics_worker src/episode_worker.cpp src/work_queue.cpp src/result_batcher.cpp
            src/speculation_chains.cpp)
add_library(imp::physics_worker ALIAS imp_physics_worker)
target_link_libraries(imp_physics_worker PUBLIC imp::physics imp::policy)
imp_set_warnings(imp_physics_worker)

# The episode worker's DDS side (requests in, results out, the handshake), shared by
# imp-physics and imp-arm-bridge --worker so that a learner cannot tell them apart.
add_library(imp_physics_worker_dds src/worker_node.cpp)
add_library(imp::physics_worker_dds ALIAS imp_physics_worker_dds)
target_link_libraries(imp_physics_worker_dds PUBLIC imp::physics_worker imp::dds imp::idl)
imp_set_warnings(imp_physics_worker_dds)

# imp-physics: the episode worker service (DDS glue only).
add_executable(imp-physics src/main.cpp)
target_link_libraries(imp-physics PRIVATE imp::physics_worker_dds)
imp_set_warnings(imp-physics)

# The live role (imp-physics --role live, src/live_role.cpp; docs/arm-bridge.md): the learner
# arm as an ArmDriver (live_arm, no DDS) under the arm bridge's logic and its DDS loop.
add_library(imp_physics_live src/live_arm.cpp)
add_library(imp::physics_live ALIAS imp_physics_live)
target_link_libraries(imp_physics_live PUBLIC imp::physics imp::arm_bridge)
imp_set_warnings(imp_physics_live)
target_sources(imp-physics PRIVATE src/live_role.cpp)
target_link_libraries(imp-physics PRIVATE imp::physics_live imp::arm_bridge_live imp::ros2)
