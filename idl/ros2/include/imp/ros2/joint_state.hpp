#pragma once
// The live arm state as ROS 2's sensor_msgs/JointState (docs/ros2.md): what
// `ros2 topic echo /joint_states` shows. ROS 2 names and QoS in one place.

#include <imp/ros2/sensor_msgsPubSubTypes.h>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace imp::ros2 {

/// ROS 2 topic /joint_states as rmw_fastrtps names it in DDS ("rt/" + name without "/").
inline constexpr const char* joint_states_topic = "rt/joint_states";
/// What fastddsgen -typeros2 registers for sensor_msgs::msg::JointState.
inline constexpr const char* joint_state_type = "sensor_msgs::msg::dds_::JointState_";

/// A JointState stamped `time_ns` (ns since the Unix epoch; split into sec and nanosec, as
/// builtin_interfaces/Time, floor division so nanosec is in [0, 1e9)). position, velocity and
/// effort are copied as given: ROS 2 wants each either as long as `names` or empty, so a vector
/// of another length is sent empty. frame_id is empty (joint states have no frame in ROS 2).
sensor_msgs::msg::JointState joint_state(const std::vector<std::string>& names,
                                         const std::vector<double>& position,
                                         const std::vector<double>& velocity,
                                         const std::vector<double>& effort, std::int64_t time_ns);

/// ROS 2's default publisher QoS (rmw_qos_profile_default): reliable, volatile, keep-last 10.
eprosima::fastdds::dds::DataWriterQos writer_qos();
/// The matching subscriber QoS (the same profile).
eprosima::fastdds::dds::DataReaderQos reader_qos();

}  // namespace imp::ros2
