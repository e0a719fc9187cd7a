add_library(imp_generator
  src/frequency_modulation.cpp
  src/lemniscate.cpp
  src/random_trajectory.cpp
  src/force_signal.cpp
  src/trajectory_spec.cpp
)
add_library(imp::generator ALIAS imp_generator)
target_include_directories(imp_generator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_generator PUBLIC imp::common Eigen3::Eigen)
imp_set_warnings(imp_generator)

# imp-generator: the trajectory service (DDS glue only).
add_executable(imp-generator src/main.cpp)
target_link_libraries(imp-generator PRIVATE imp::generator imp::physics imp::dds imp::idl)
imp_set_warnings(imp-generator)
