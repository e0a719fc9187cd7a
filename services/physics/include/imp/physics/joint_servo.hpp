#pragma once
// One joint's PID servo, independent of the physics engine. It runs at the physics rate.
//   torque_pid:     tau = kp e + ki I + kd de/dt, clamped to +-torque_limit
//   velocity_motor: v*  = kp e + ki I + kd de/dt, clamped to +-velocity_limit; the engine's
//                   motor then drives the joint towards v* with at most max_impulse per step.
// Anti-windup: the integral only grows while the output is not saturated in the direction of
// the error, and |ki I| never exceeds the output bound.

#include "imp/physics/scene.hpp"

namespace imp::physics {

class JointServo {
 public:
  void reset() { integral_ = 0.0; }
  /// `error` = target - q (rad), `error_rate` = target velocity - qd (rad/s), `dt` (s).
  /// Returns the torque (N m) or the target velocity (rad/s), depending on the mode;
  /// 0 for passive joints.
  double update(const JointActuation& params, double error, double error_rate, double dt);
  double integral() const { return integral_; }

 private:
  double integral_ = 0.0;  ///< rad s
};

}  // namespace imp::physics
