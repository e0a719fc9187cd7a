#pragma once
// Where an arm's joints are for given joint angles, and its mechanical energy, from the scene's
// description alone (no physics world): the viewer draws an arm from its live state
// (imp/arm/state carries angles, not poses). The chain is the one PhysicsWorld builds: the
// base frame at base.position turned by base.yaw about world z; joint 0 at base.height above
// the base; each link a box along its own z axis from its joint to the next; joint i turns
// link i about its axis (link frame) by q[i], right-handed.

#include "imp/physics/scene.hpp"

#include <Eigen/Core>

#include <vector>

namespace imp::viewer {

/// World positions (m) of the pedestal's foot, each joint's pivot and the tip of the last
/// link: joints + 2 points. Throws std::invalid_argument when q's size is not the arm's
/// joint count or a value is not finite.
std::vector<Eigen::Vector3d> joint_points(const physics::ArmSpec& arm, const std::vector<double>& q);

/// Kinetic + gravitational potential energy (J) of the arm's links, potential zero at z = 0,
/// as PhysicsWorld::mechanical_energy counts it (uniform boxes, the scene's gravity). Same
/// argument checks as joint_points, for qd too.
double mechanical_energy(const physics::ArmSpec& arm, const Eigen::Vector3d& gravity,
                         const std::vector<double>& q, const std::vector<double>& qd);

}  // namespace imp::viewer
