add_library(imp_cli
  src/episode_command.cpp
  src/learn_command.cpp
  src/plot_command.cpp
  src/tail_command.cpp
  src/ps_command.cpp
  src/live_command.cpp
)
add_library(imp::cli ALIAS imp_cli)
target_include_directories(imp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_cli PUBLIC imp::learner imp::physics imp::generator imp::dds imp::logger
                              CLI11::CLI11)
imp_set_warnings(imp_cli)

add_executable(imp src/main.cpp)
target_link_libraries(imp PRIVATE imp::cli)
imp_set_warnings(imp)
install(TARGETS imp RUNTIME DESTINATION bin)
