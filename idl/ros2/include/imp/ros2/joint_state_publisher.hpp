#pragma once
// Publishes sensor_msgs/JointState on rt/joint_states with ROS 2's type name and default QoS,
// on the participant of the service it belongs to (same domain: ROS_DOMAIN_ID must equal the
// service's --domain for a ROS 2 node to see it).

#include "imp/dds/participant.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace imp::ros2 {

class JointStatePublisher {
 public:
  /// Throws std::runtime_error when the writer cannot be created.
  JointStatePublisher(dds::Node& node, std::vector<std::string> joint_names);
  /// False when the middleware refused the sample.
  bool publish(const std::vector<double>& q, const std::vector<double>& qd,
               const std::vector<double>& effort, std::int64_t time_ns);
  int matched() const;

 private:
  std::vector<std::string> names_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

}  // namespace imp::ros2
