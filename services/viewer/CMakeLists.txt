# imp-viewer (docs/viewer.md): the viewer's logic without DDS (imp_viewer: kinematics, the
# Foxglove WebSocket protocol, its channels' JSON, the WebSocket/HTTP server) and the thin
# imp-viewer service. websocketpp (header-only) on standalone asio, Debian packages.
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)

add_library(imp_viewer
  src/arm_kinematics.cpp
  src/foxglove_protocol.cpp
  src/view_messages.cpp
  src/static_files.cpp
  src/ws_server.cpp
)
add_library(imp::viewer ALIAS imp_viewer)
target_include_directories(imp_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(imp_viewer SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
target_link_libraries(imp_viewer PUBLIC imp::physics Eigen3::Eigen nlohmann_json::nlohmann_json
                                 PRIVATE Threads::Threads)
imp_set_warnings(imp_viewer)

# live.idl is the omgidl schema of the raw imp/arm/state channel: embedded at configure time.
set(live_idl ${PROJECT_SOURCE_DIR}/idl/live.idl)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${live_idl})
file(READ ${live_idl} IMP_LIVE_IDL_TEXT)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/live_idl_text.cpp.in
  "namespace imp::viewer {\nextern const char* const live_idl_text;\nconst char* const live_idl_text = R\"IMPIDL(@IMP_LIVE_IDL_TEXT@)IMPIDL\";\n}\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/live_idl_text.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/live_idl_text.cpp @ONLY)

add_executable(imp-viewer main.cpp ${CMAKE_CURRENT_BINARY_DIR}/live_idl_text.cpp)
target_link_libraries(imp-viewer PRIVATE imp::viewer imp::dds imp::idl imp::physics imp::generator)
target_compile_definitions(imp-viewer PRIVATE
  IMP_VIEWER_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web"
  IMP_VIEWER_THREE_DIR="${PROJECT_SOURCE_DIR}/tests/node-viewer/node_modules/three")
imp_set_warnings(imp-viewer)
install(TARGETS imp-viewer RUNTIME DESTINATION bin)

# Test helper (not installed): prints every imp/arm/state sample as one JSON line, full
# precision, so that tests compare what the viewer sends with what DDS carried.
add_executable(imp-arm-state-dump tools/arm_state_dump.cpp)
target_link_libraries(imp-arm-state-dump PRIVATE imp::dds imp::idl nlohmann_json::nlohmann_json)
imp_set_warnings(imp-arm-state-dump)

# Test helper (not installed): a ROS 2-style subscriber of rt/joint_states (docs/ros2.md).
add_executable(imp-ros2-probe tools/ros2_joint_state_probe.cpp)
target_link_libraries(imp-ros2-probe PRIVATE imp::ros2 imp::dds imp::idl)
imp_set_warnings(imp-ros2-probe)
