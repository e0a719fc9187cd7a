# ROS 2 on the wire (docs/ros2.md): sensor_msgs/JointState as ROS 2 Humble defines it, generated
# with fastddsgen -typeros2 so that the registered type names are ROS 2's
# ("sensor_msgs::msg::dds_::JointState_"). imp_ros2_idl: the generated types; imp_ros2: the
# conversion from the live arm state (no DDS entities) and the publisher on rt/joint_states.
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated/imp/ros2)
set(out ${gen}/sensor_msgs.cxx ${gen}/sensor_msgsPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${out} ${gen}/sensor_msgs.h ${gen}/sensor_msgsPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${FASTDDSGEN} -typeros2 -replace -d ${gen} ${CMAKE_CURRENT_SOURCE_DIR}/sensor_msgs.idl
  # Decoders refuse what does not fit their bounds instead of cutting it (as for idl/imp.idl).
  COMMAND ${CMAKE_COMMAND} -DFILE=${gen}/sensor_msgs.cxx -DIDL=${CMAKE_CURRENT_SOURCE_DIR}/sensor_msgs.idl
          -P ${CMAKE_CURRENT_SOURCE_DIR}/../bounded_strings.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sensor_msgs.idl ${CMAKE_CURRENT_SOURCE_DIR}/../bounded_strings.cmake
  COMMENT "fastddsgen -typeros2: generating the ROS 2 types from sensor_msgs.idl"
  VERBATIM)
add_library(imp_ros2_idl ${out})
add_library(imp::ros2_idl ALIAS imp_ros2_idl)
target_include_directories(imp_ros2_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated
  ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(imp_ros2_idl PUBLIC fastrtps fastcdr)

add_library(imp_ros2 src/joint_state.cpp src/joint_state_publisher.cpp)
add_library(imp::ros2 ALIAS imp_ros2)
target_include_directories(imp_ros2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_ros2 PUBLIC imp::ros2_idl imp::dds)
imp_set_warnings(imp_ros2)
