add_library(imp_common
  src/json_config.cpp
  src/json_guard.cpp
  src/regular_file.cpp
  src/printable.cpp
  src/teardown_watchdog.cpp
  src/cpu_scheduling.cpp
)
add_library(imp::common ALIAS imp_common)
target_include_directories(imp_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_common PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen)
imp_set_warnings(imp_common)

# The version and build id (imp/common/version.hpp): a tiny generated .cpp, regenerated at
# every build and rewritten only when `git describe` changes (version_id.cmake).
find_package(Git QUIET)
set(IMP_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(imp_version_id
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/src/version.cpp.in
          -DOUT=${IMP_VERSION_CPP} -DVERSION=${PROJECT_VERSION} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DGIT=${GIT_EXECUTABLE} -P ${CMAKE_CURRENT_SOURCE_DIR}/version_id.cmake
  BYPRODUCTS ${IMP_VERSION_CPP}
  VERBATIM)
add_library(imp_version STATIC ${IMP_VERSION_CPP})
add_library(imp::version ALIAS imp_version)
add_dependencies(imp_version imp_version_id)
target_include_directories(imp_version PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
imp_set_warnings(imp_version)

# The DDS layer: the only place participants are created (loopback-only by default).
# Libraries with logic never link it; services' main.cpp files and integration tests do.
add_library(imp_dds
  src/dds/participant.cpp
  src/dds/leading_string_filter.cpp
  src/dds/endpoints.cpp
  src/dds/contract_bounds.cpp
  src/dds/log_sink.cpp
  src/dds/service_runtime.cpp
  src/dds/security.cpp
  src/dds/domain.cpp
)
add_library(imp::dds ALIAS imp_dds)
target_include_directories(imp_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_dds PUBLIC imp::common imp::version imp::idl fastrtps fastcdr spdlog::spdlog
                              CLI11::CLI11 Threads::Threads)
imp_set_warnings(imp_dds)
