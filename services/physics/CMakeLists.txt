add_library(imp_physics
  src/scene.cpp
  src/scene_file.cpp
  src/impedance.cpp
  src/joint_servo.cpp
  src/interaction.cpp
  src/physics_world.cpp
  src/episode.cpp
  src/episode_io.cpp
)
add_library(imp::physics ALIAS imp_physics)
target_include_directories(imp_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_physics
  PUBLIC imp::common imp::generator Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::BULLET)
imp_set_warnings(imp_physics)
