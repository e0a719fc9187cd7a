#pragma once
// The --ros2 option of the live loop, shared by imp-physics --role live and imp-arm-bridge so
// that both put the same sensor_msgs/JointState on rt/joint_states (docs/ros2.md): names from
// the arm configuration, q, qd and effort of every cycle's imp/arm/state sample, stamped with
// the wall clock when written.

#include "imp/arm_bridge/bridge_config.hpp"
#include "imp/arm_bridge/live_node.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/ros2/joint_state_publisher.hpp"

#include <memory>

namespace imp::arm_bridge {

/// Whether /joint_states is wanted: the --ros2 flag, or IMP_ROS2=1 in the environment.
bool ros2_joint_states_wanted(bool flag);

/// Creates the JointState writer on the service's participant, logs it, and appends its
/// publishing to `run.after_cycle` (after any callback already there). The returned
/// publisher must outlive run_live. Throws std::runtime_error when the writer cannot be made.
std::unique_ptr<ros2::JointStatePublisher> add_ros2_joint_states(dds::ServiceRuntime& rt,
                                                                 const BridgeConfig& cfg,
                                                                 LiveRunOptions& run);

}  // namespace imp::arm_bridge
