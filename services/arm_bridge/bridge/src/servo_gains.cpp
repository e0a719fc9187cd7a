#include "imp/arm_bridge/servo_gains.hpp"

#include <cmath>

namespace imp::arm_bridge {

ServoGainScale servo_gain_scale(double kt, double kp_override, double kd_override) {
  const double amps_per_tick = kAmpsPerCurrentUnit * kTicksPerRad;  // A per rad of error, x1 unit
  ServoGainScale s;
  s.kp_per_p_tbl = kp_override > 0 ? kp_override : kt * amps_per_tick / 128.0;
  s.kd_per_d_tbl = kd_override > 0 ? kd_override : kt * amps_per_tick / 16.0 * kServoTickS;
  return s;
}

std::uint16_t gain_to_tbl(double gain, double per_tbl) {
  if (!(gain > 0) || !(per_tbl > 0)) return 0;
  const double t = std::round(gain / per_tbl);
  return t >= kMaxGainTbl ? kMaxGainTbl : static_cast<std::uint16_t>(t);
}

double tbl_to_gain(std::uint16_t tbl, double per_tbl) { return tbl * per_tbl; }

}  // namespace imp::arm_bridge
