# The logger: recording formats (MCAP, and the older JSON lines), rotation, reading, log filters
# and formatting (imp_logger, no DDS entities: it links imp::idl only for the generated data
# types and their type supports) and the thin imp-logger service.
find_path(ZSTD_INCLUDE_DIR zstd.h REQUIRED)
find_library(ZSTD_LIBRARY zstd REQUIRED)

# The IDL text goes into the MCAP schemas: embedded at configure time from idl/, and CMake
# configures again when an .idl file changes.
set(idl_dir ${PROJECT_SOURCE_DIR}/idl)
file(READ ${idl_dir}/imp.idl IMP_IDL_TEXT)
file(READ ${idl_dir}/live.idl LIVE_IDL_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${idl_dir}/imp.idl ${idl_dir}/live.idl)
configure_file(src/idl_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/idl_text.cpp @ONLY)

add_library(imp_logger
  src/msg_json.cpp
  src/live_json.cpp
  src/log_format.cpp
  src/recording_writer.cpp
  src/recording_reader.cpp
  src/recording_names.cpp
  src/status_table.cpp
  src/mcap_writer.cpp
  src/mcap_reader.cpp
  src/mcap_recording.cpp
  src/topic_types.cpp
  src/log_gaps.cpp
  src/sample_losses.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/idl_text.cpp
)
add_library(imp::logger ALIAS imp_logger)
target_include_directories(imp_logger PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(imp_logger PRIVATE ${ZSTD_INCLUDE_DIR})
target_link_libraries(imp_logger PUBLIC imp::idl imp::common nlohmann_json::nlohmann_json
                      PRIVATE ${ZSTD_LIBRARY})
imp_set_warnings(imp_logger)

add_executable(imp-logger main.cpp)
target_link_libraries(imp-logger PRIVATE imp::logger imp::dds)
imp_set_warnings(imp-logger)
install(TARGETS imp-logger RUNTIME DESTINATION bin)
