#pragma once
// Lemniscate paths for the partner body of configuration 1 (the paper's "body which describes
// a lemniscate trajectory"). Positions and velocities are analytic.

#include "imp/generator/frequency_modulation.hpp"

#include <Eigen/Core>

namespace imp::gen {

enum class LemniscateShape {
  bernoulli,  ///< x = a cos s / (1 + sin^2 s), y = a sin s cos s / (1 + sin^2 s)
  gerono      ///< x = a cos s,                y = a sin s cos s
};

struct LemniscateSpec {
  LemniscateShape shape = LemniscateShape::bernoulli;
  Eigen::Vector3d centre{0.0, 0.0, 0.0};  ///< m, world frame
  double size = 1.0;                      ///< m, the half-width a (the curve spans [-a, a])
  /// Unit vectors spanning the plane of the curve (first: the curve's long axis), world frame.
  Eigen::Vector3d axis_u{1.0, 0.0, 0.0};
  Eigen::Vector3d axis_v{0.0, 0.0, 1.0};
  double period = 6.0;  ///< s, one revolution (360 steps of 1/60 s in the paper)
  double phase = 0.0;   ///< rad, curve parameter at t = 0
  /// How the frequency changes during the episode (default: constant 1 / period).
  FrequencyModulation modulation;
};

/// The curve parameter is s = 2 pi t / period + phase (one period closes the curve), or with
/// a modulation s = phase + 2 pi * integral_0^t f.
class Lemniscate {
 public:
  explicit Lemniscate(const LemniscateSpec& spec);
  Eigen::Vector3d position(double t) const;  ///< m
  Eigen::Vector3d velocity(double t) const;  ///< m/s, the exact time derivative of position
  const LemniscateSpec& spec() const { return spec_; }
  const FrequencySchedule& schedule() const { return schedule_; }

 private:
  bool constant_rate() const;
  double curve_parameter(double t) const;
  LemniscateSpec spec_;
  FrequencySchedule schedule_;
};

}  // namespace imp::gen
