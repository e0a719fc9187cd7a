# URDF arms as scene arms (docs/urdf.md): urdfdom (liburdfdom-dev), no CLI, no DDS.
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
add_library(imp_urdf_import src/urdf_import.cpp)
add_library(imp::urdf_import ALIAS imp_urdf_import)
target_include_directories(imp_urdf_import PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_urdf_import PUBLIC imp::physics PRIVATE PkgConfig::URDFDOM)
imp_set_warnings(imp_urdf_import)

add_library(imp_cli
  src/episode_command.cpp
  src/learn_command.cpp
  src/plot_command.cpp
  src/tail_command.cpp
  src/ps_command.cpp
  src/live_command.cpp
  src/replay_command.cpp
  src/gnuplot.cpp
  src/episode_plot.cpp
  src/urdf_command.cpp
)
add_library(imp::cli ALIAS imp_cli)
target_include_directories(imp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_cli PUBLIC imp::learner imp::physics imp::generator imp::dds imp::logger
                              imp::urdf_import
                              CLI11::CLI11)
imp_set_warnings(imp_cli)

add_executable(imp src/main.cpp)
target_link_libraries(imp PRIVATE imp::cli)
imp_set_warnings(imp)
install(TARGETS imp RUNTIME DESTINATION bin)
