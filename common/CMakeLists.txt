add_library(imp_common
  src/json_config.cpp
)
add_library(imp::common ALIAS imp_common)
target_include_directories(imp_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_common PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen)
imp_set_warnings(imp_common)
