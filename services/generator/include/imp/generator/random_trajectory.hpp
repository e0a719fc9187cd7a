#pragma once
// Random interpolated joint trajectories (the paper's "random interpolated trajectory"):
// seeded waypoints inside the joint limits, joined by a C2-smooth curve that starts at the
// start posture and starts and ends at rest, scaled so that velocity and acceleration limits
// hold at every sample.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace imp::gen {

struct RandomTrajectorySpec {
  std::uint64_t seed = 1;
  std::size_t waypoints = 6;      ///< random waypoints after the start posture (>= 1)
  double margin = 0.2;            ///< rad kept free inside each joint limit
  double max_velocity = 1.0;      ///< rad/s, per joint
  double max_acceleration = 4.0;  ///< rad/s^2, per joint
};

/// A joint trajectory sampled at a fixed period: (samples x joints) row-major.
struct JointSamples {
  std::size_t samples = 0;
  std::size_t joints = 0;
  std::vector<double> q;    ///< rad
  std::vector<double> qd;   ///< rad/s
  std::vector<double> qdd;  ///< rad/s^2
};

/// Generates `samples` samples at `period` spacing. Deterministic for a given seed on any
/// machine (the RNG and its mapping to doubles are the project's own, not std::distributions).
/// Throws std::invalid_argument on inconsistent sizes or a start outside [lower+margin, upper-margin]
/// widened to the limits (a start inside the limits but within the margin is accepted).
JointSamples random_interpolated_trajectory(const RandomTrajectorySpec& spec,
                                            const std::vector<double>& start,
                                            const std::vector<double>& lower,
                                            const std::vector<double>& upper, double period,
                                            std::size_t samples);

}  // namespace imp::gen
