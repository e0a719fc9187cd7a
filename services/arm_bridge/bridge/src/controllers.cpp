#include "imp/arm_bridge/controllers.hpp"

#include <algorithm>
#include <cmath>

namespace imp::arm_bridge {

JointOutput host_torque_output(const JointReading& r, const JointCommand& c,
                               const JointConfig& joint, double margin, double kt) {
  JointOutput out;
  double tau = c.kp * (c.q - r.position_rad) + c.kd * (c.qd - r.velocity_rad_s);
  const double cap = std::min(c.torque_limit, joint.current_limit_a * kt);
  if (std::abs(tau) > cap) {
    tau = std::clamp(tau, -cap, cap);
    out.clamped = true;
  }
  // Never accelerate a joint that is already too fast, nor push one further out of its range.
  const bool too_fast = std::abs(r.velocity_rad_s) > joint.velocity_limit && tau * r.velocity_rad_s > 0;
  const bool outward = (r.position_rad > joint.max_rad - margin && tau > 0) ||
                       (r.position_rad < joint.min_rad + margin && tau < 0);
  if (too_fast || outward) {
    tau = 0.0;
    out.clamped = true;
  }
  out.goal.current_a = std::clamp(tau / kt, -joint.current_limit_a, joint.current_limit_a);
  out.goal.position_rad = r.position_rad;  // ignored in mode 0
  return out;
}

JointOutput servo_pd_output(const JointReading& r, const JointCommand& c,
                            const JointConfig& joint, double kt, const ServoGainScale& scale) {
  JointOutput out;
  out.goal.position_rad = c.q;
  if (std::abs(r.velocity_rad_s) > joint.velocity_limit) {
    out.goal.position_rad = r.position_rad;
    out.clamped = true;
  }
  out.goal.position_p_tbl = gain_to_tbl(c.kp, scale.kp_per_p_tbl);
  out.goal.position_d_tbl = gain_to_tbl(c.kd, scale.kd_per_d_tbl);
  const double cap = c.torque_limit / kt;
  out.goal.current_a = std::clamp(cap, 0.0, joint.current_limit_a);
  if (cap > joint.current_limit_a) out.clamped = true;
  return out;
}

}  // namespace imp::arm_bridge
