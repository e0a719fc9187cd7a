#include "imp/policy/oscillation_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace imp::policy {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kHysteresis = 0.1;  ///< fraction of the running peak
}  // namespace

void OscillationEstimator::restart_on_axis(int axis) {
  axis_ = axis;
  peak_ = 0.0;
  armed_sign_ = 0;
  have_last_ = false;
  last_up_ = prev_up_ = last_down_ = prev_down_ = -1.0;
  last_direction_ = 0;
  frequency_ = 0.0;
}

void OscillationEstimator::observe(double time, const Eigen::Vector3d& force,
                                   const std::vector<double>& qd) {
  time_ = time;
  if (force_velocity_.size() < qd.size()) force_velocity_.resize(qd.size(), {0.0, 0.0, 0.0});
  std::array<double, 3> work{0.0, 0.0, 0.0};
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(force[k])) continue;
    sum_squares_[k] += force[k] * force[k];
    for (std::size_t j = 0; j < qd.size(); ++j) {
      if (std::isfinite(qd[j])) force_velocity_[j][k] += force[k] * qd[j];
    }
  }
  for (const auto& fv : force_velocity_) {
    for (int k = 0; k < 3; ++k) work[k] += std::fabs(fv[k]);
  }
  const bool moved = work[0] + work[1] + work[2] > 0.0;
  const std::array<double, 3>& score = moved ? work : sum_squares_;
  int best = 0;
  for (int k = 1; k < 3; ++k) {
    if (score[k] > score[best]) best = k;
  }
  if (score[best] <= 0.0) return;  // no signal yet
  // Switch axes only for a clear winner, so that two equal components do not flip-flop.
  if (axis_ < 0 || score[best] > 2.0 * score[axis_]) {
    if (best != axis_) restart_on_axis(best);
  }
  const double v = force[axis_];
  if (!std::isfinite(v)) return;
  peak_ = std::max(peak_, std::fabs(v));
  const double band = kHysteresis * peak_;
  // armed_sign_: which side the signal was clearly on (beyond the band) since the last
  // crossing; only a crossing away from that side counts, so noise near zero does not.
  if (have_last_ && armed_sign_ != 0) {
    const bool up = armed_sign_ < 0 && v > 0.0 && last_value_ <= 0.0;
    const bool down = armed_sign_ > 0 && v < 0.0 && last_value_ >= 0.0;
    if (up || down) {
      const double t = last_time_ + (time - last_time_) * (-last_value_) / (v - last_value_);
      double& last = up ? last_up_ : last_down_;
      double& prev = up ? prev_up_ : prev_down_;
      prev = last;
      last = t;
      if (prev >= 0.0 && last > prev) frequency_ = 1.0 / (last - prev);
      last_direction_ = up ? 1 : -1;
      last_crossing_ = t;
      armed_sign_ = 0;
      ++crossings_;
    }
  }
  if (armed_sign_ == 0 && std::fabs(v) > band) armed_sign_ = v > 0.0 ? 1 : -1;
  last_value_ = v;
  last_time_ = time;
  have_last_ = true;
}

double OscillationEstimator::phase() const {
  if (frequency_ <= 0.0 || last_direction_ == 0) return 0.0;
  const double base = last_direction_ == 1 ? 0.0 : kPi;
  const double advanced = base + 2.0 * kPi * frequency_ * (time_ - last_crossing_);
  const double wrapped = std::fmod(advanced, 2.0 * kPi);
  return wrapped < 0.0 ? wrapped + 2.0 * kPi : wrapped;
}

}  // namespace imp::policy
