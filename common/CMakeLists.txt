add_library(imp_common
  src/json_config.cpp
  src/json_guard.cpp
  src/regular_file.cpp
  src/printable.cpp
)
add_library(imp::common ALIAS imp_common)
target_include_directories(imp_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_common PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen)
imp_set_warnings(imp_common)

# The DDS layer: the only place participants are created (loopback-only by default).
# Libraries with logic never link it; services' main.cpp files and integration tests do.
add_library(imp_dds
  src/dds/participant.cpp
  src/dds/endpoints.cpp
  src/dds/log_sink.cpp
  src/dds/service_runtime.cpp
)
add_library(imp::dds ALIAS imp_dds)
target_include_directories(imp_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_dds PUBLIC imp::common imp::idl fastrtps fastcdr spdlog::spdlog
                              CLI11::CLI11 Threads::Threads)
imp_set_warnings(imp_dds)
