#pragma once
// A causal estimate of the partner's frequency and phase from the interaction force, for
// policies whose impedance should follow a partner that changes its frequency (issue 11
// item 3). It sees only the samples up to now: nothing of the trajectory spec.
//
// The signal is the component of the interaction force (world frame) that does the most work
// on the arm: the largest sum over learner joints j of |sum over steps F_k qd_j| (a component
// perpendicular to the arm's motion, like the Gerono path's sideways one at twice the
// frequency, correlates with no joint's velocity), or the largest mean square while the joints
// have not moved. Its zero crossings, found with hysteresis (the signal must leave a band of
// +-10% of its running peak before the next crossing counts) and placed by linear
// interpolation between control steps, give
// - the frequency: 1 / (time between the last two crossings in the same direction), which
//   an offset of the signal does not bias, updated at every crossing (twice per period);
// - the phase: pi per crossing since the last upward one, advanced at the estimated frequency
//   between crossings.
// Before two crossings in the same direction the frequency is 0 (unknown) and the phase 0.

#include <Eigen/Core>

#include <array>
#include <vector>

namespace imp::policy {

class OscillationEstimator {
 public:
  /// One control step's observation (time in s, force in N). Times must increase.
  /// `qd`: the learner joints' velocities (rad/s), which choose the force component.
  void observe(double time, const Eigen::Vector3d& force, const std::vector<double>& qd);
  double frequency() const { return frequency_; }  ///< Hz, 0 until known
  double phase() const;                            ///< rad in [0, 2 pi), 0 until known
  int crossings() const { return crossings_; }

 private:
  void restart_on_axis(int axis);

  std::array<double, 3> sum_squares_{0.0, 0.0, 0.0};
  std::vector<std::array<double, 3>> force_velocity_;  ///< per joint: sum of F_k qd_j
  int axis_ = -1;
  double peak_ = 0.0;       ///< running max |signal| on the current axis
  int armed_sign_ = 0;      ///< sign of the last excursion beyond the hysteresis band
  double last_value_ = 0.0;
  double last_time_ = 0.0;
  bool have_last_ = false;
  double last_up_ = -1.0, prev_up_ = -1.0;      ///< times of upward crossings (-1: none)
  double last_down_ = -1.0, prev_down_ = -1.0;  ///< downward crossings
  int last_direction_ = 0;   ///< +1 after an upward crossing, -1 after a downward one
  double last_crossing_ = 0.0;
  double time_ = 0.0;
  double frequency_ = 0.0;
  int crossings_ = 0;
};

}  // namespace imp::policy
