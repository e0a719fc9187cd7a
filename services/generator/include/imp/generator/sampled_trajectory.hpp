#pragma once
// What the generator hands to the physics library: everything that is driven during one
// episode, sampled at the control rate.

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace imp::gen {

/// How the partner acts on the learner's end effector during the episode.
enum class PartnerKind {
  none,  ///< nothing drives the partner (scenes whose partner is a second arm, or free runs)
  path,  ///< a body moves along partner_position (m, world frame); the scene's spring couples it
  force  ///< partner_force (N, world frame) acts directly at the end effector
};

/// One episode's driven signals. Sample k belongs to time t_k = k * control_period, for
/// k = 0 .. steps (steps + 1 samples, so that the physics can interpolate inside the last
/// control step). Joint targets are held constant during a control step; the partner's
/// position and force are interpolated linearly between samples at the physics substeps.
struct SampledTrajectory {
  double control_period = 1.0 / 60.0;  ///< s
  std::size_t steps = 0;               ///< control steps in the episode
  std::size_t joints = 0;              ///< joints of the driven arm

  /// (steps + 1) x joints, row-major: target angle (rad) and its time derivative (rad/s).
  std::vector<double> q_target;
  std::vector<double> qd_target;

  PartnerKind partner = PartnerKind::none;
  std::vector<Eigen::Vector3d> partner_position;  ///< steps + 1 samples (m) when partner == path
  std::vector<Eigen::Vector3d> partner_velocity;  ///< steps + 1 samples (m/s) when partner == path
  std::vector<Eigen::Vector3d> partner_force;     ///< steps + 1 samples (N) when partner == force

  double target(std::size_t step, std::size_t joint) const { return q_target[step * joints + joint]; }
  double target_velocity(std::size_t step, std::size_t joint) const {
    return qd_target[step * joints + joint];
  }
};

}  // namespace imp::gen
