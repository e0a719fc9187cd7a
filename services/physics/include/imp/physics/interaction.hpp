#pragma once
// The interaction spring between the learner's end effector and its partner (a body on a
// path, or the teacher's end effector). Pure functions: no engine state.

#include <Eigen/Core>

namespace imp::physics {

struct SpringState {
  Eigen::Vector3d force_on_self = Eigen::Vector3d::Zero();  ///< N, acts on the "self" end
  double elongation = 0.0;                                  ///< m, length - rest length
  double elastic_energy = 0.0;                              ///< J, 0.5 k elongation^2
};

/// A linear spring-damper from `self` to `other` (positions in m, velocities in m/s).
/// With rest length 0 the damper acts on the whole relative velocity; otherwise along the
/// spring's direction only.
SpringState spring_between(const Eigen::Vector3d& self_pos, const Eigen::Vector3d& self_vel,
                           const Eigen::Vector3d& other_pos, const Eigen::Vector3d& other_vel,
                           double stiffness, double damping, double rest_length);

}  // namespace imp::physics
