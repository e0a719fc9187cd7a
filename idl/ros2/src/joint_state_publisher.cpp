#include "imp/ros2/joint_state_publisher.hpp"

#include "imp/dds/endpoints.hpp"
#include "imp/ros2/joint_state.hpp"

#include <stdexcept>

namespace imp::ros2 {

JointStatePublisher::JointStatePublisher(dds::Node& node, std::vector<std::string> joint_names)
    : names_(std::move(joint_names)) {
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
