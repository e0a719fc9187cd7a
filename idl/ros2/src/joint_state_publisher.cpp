#include "imp/ros2/joint_state_publisher.hpp"

#include "imp/dds/endpoints.hpp"
#include "imp/ros2/joint_state.hpp"

#include <stdexcept>
#include <string>

namespace imp::ros2 {

JointStatePublisher::JointStatePublisher(dds::Node& node, std::vector<std::string> joint_names)
    : names_(std::move(joint_names)) {
  // JointState holds 16 joints of names of at most 255 characters (idl/ros2/sensor_msgs.idl):
  // a longer name would be cut on the wire, so it is refused here.
  if (names_.size() > 16) {
    throw std::invalid_argument("JointState: " + std::to_string(names_.size()) +
                                " joints, at most 16 fit the message");
  }
  for (const auto& n : names_) {
    if (n.size() > 255) {
      throw std::invalid_argument("JointState: joint name '" + n.substr(0, 32) +
                                  "...' is longer than 255 characters");
    }
  }
  auto* topic = node.topic(joint_states_topic,
                           eprosima::fastdds::dds::TypeSupport(
                               new dds::GuardedPubSub<sensor_msgs::msg::JointStatePubSubType>()));
  writer_ = node.publisher()->create_datawriter(topic, writer_qos());
  if (!writer_) throw std::runtime_error(std::string("cannot create DDS writer on ") + joint_states_topic);
}

bool JointStatePublisher::publish(const std::vector<double>& q, const std::vector<double>& qd,
                                  const std::vector<double>& effort, std::int64_t time_ns) {
  sensor_msgs::msg::JointState m = joint_state(names_, q, qd, effort, time_ns);
  return writer_->write(&m);
}

int JointStatePublisher::matched() const {
  eprosima::fastdds::dds::PublicationMatchedStatus s;
  writer_->get_publication_matched_status(s);
  return s.current_count;
}

}  // namespace imp::ros2
