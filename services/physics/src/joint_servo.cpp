#include "imp/physics/joint_servo.hpp"

#include <algorithm>
#include <cmath>

namespace imp::physics {

double JointServo::update(const JointActuation& p, double error, double error_rate, double dt) {
  if (p.mode == ActuationMode::none) return 0.0;
  const double bound = p.mode == ActuationMode::torque_pid ? p.torque_limit : p.velocity_limit;

  const double unintegrated = p.kp * error + p.kd * error_rate;
  const double candidate = integral_ + error * dt;
  const double trial = unintegrated + p.ki * candidate;
  // Integrate unless that pushes an already saturated output further out.
  const bool winding_up = std::fabs(trial) > bound && (trial > 0.0) == (error > 0.0);
  if (!winding_up) integral_ = candidate;
  if (p.ki > 0.0) {
    const double max_integral = bound / p.ki;
    integral_ = std::clamp(integral_, -max_integral, max_integral);
  }
  return std::clamp(unintegrated + p.ki * integral_, -bound, bound);
}

}  // namespace imp::physics
