#include "imp/ros2/joint_state.hpp"

#include <imp/msg/bounded_text.hpp>

#include <type_traits>

namespace imp::ros2 {

sensor_msgs::msg::JointState joint_state(const std::vector<std::string>& names,
                                         const std::vector<double>& position,
                                         const std::vector<double>& velocity,
                                         const std::vector<double>& effort, std::int64_t time_ns) {
  sensor_msgs::msg::JointState m;
  std::int64_t sec = time_ns / 1000000000;
  std::int64_t nsec = time_ns % 1000000000;
  if (nsec < 0) {
    nsec += 1000000000;
    --sec;
  }
  m.header().stamp().sec(static_cast<std::int32_t>(sec));
  m.header().stamp().nanosec(static_cast<std::uint32_t>(nsec));
  m.name(imp::msg::to_sequence<std::remove_reference_t<decltype(m.name())>>(names));
  auto same_length = [&](const std::vector<double>& v) {
    return v.size() == names.size() ? v : std::vector<double>{};
  };
  m.position(same_length(position));
  m.velocity(same_length(velocity));
  m.effort(same_length(effort));
  return m;
}

eprosima::fastdds::dds::DataWriterQos writer_qos() {
  using namespace eprosima::fastdds::dds;
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 10;
  return q;
}

eprosima::fastdds::dds::DataReaderQos reader_qos() {
  using namespace eprosima::fastdds::dds;
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 10;
  return q;
}

}  // namespace imp::ros2
