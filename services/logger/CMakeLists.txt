# The logger: recording format, rotation, reading, log filters and formatting (imp_logger, no DDS
# entities: it links imp::idl only for the generated data types) and the thin imp-logger service.
add_library(imp_logger
  src/msg_json.cpp
  src/log_format.cpp
  src/recording_writer.cpp
  src/recording_reader.cpp
  src/status_table.cpp
)
add_library(imp::logger ALIAS imp_logger)
target_include_directories(imp_logger PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_logger PUBLIC imp::idl nlohmann_json::nlohmann_json)
imp_set_warnings(imp_logger)

add_executable(imp-logger main.cpp)
target_link_libraries(imp-logger PRIVATE imp::logger imp::dds)
imp_set_warnings(imp-logger)
install(TARGETS imp-logger RUNTIME DESTINATION bin)
