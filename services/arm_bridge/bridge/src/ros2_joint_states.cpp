#include "imp/arm_bridge/ros2_joint_states.hpp"

#include <cstdlib>
#include <string>
#include <utility>

namespace imp::arm_bridge {

bool ros2_joint_states_wanted(bool flag) {
  const char* env = std::getenv("IMP_ROS2");
  return flag || (env && std::string(env) == "1");
}

std::unique_ptr<ros2::JointStatePublisher> add_ros2_joint_states(dds::ServiceRuntime& rt,
                                                                 const BridgeConfig& cfg,
                                                                 LiveRunOptions& run) {
  std::vector<std::string> names;
  for (const auto& j : cfg.joints) names.push_back(j.name);
  auto publisher = std::make_unique<ros2::JointStatePublisher>(rt.node(), names);
  rt.log().info("ROS 2: publishing sensor_msgs/JointState on /joint_states (DDS rt/joint_states, "
                "domain {})", rt.node().participant()->get_domain_id());
  ros2::JointStatePublisher* p = publisher.get();
  // The JointState's header.stamp is the imp/arm/state sample's time_ns: the same reading.
  run.after_cycle = [p, before = std::move(run.after_cycle)](const StateSample& s, std::int64_t time_ns) {
    if (before) before(s, time_ns);
    p->publish(s.q, s.qd, s.effort, time_ns);
  };
  return publisher;
}

}  // namespace imp::arm_bridge
