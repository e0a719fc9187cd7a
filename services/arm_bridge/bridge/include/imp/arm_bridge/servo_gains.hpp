#pragma once
// servo_pd: a joint's stiffness kp (N m/rad) and damping kd (N m s/rad) as the servo's
// Position P and D Gain register values (Operating Mode 5, current-based position).
//
// The model of the mode-5 loop (DYNAMIXEL-FACTS §5.4 and §5.5; docs/arm-bridge.md states it and
// how it was checked against the emulator): every servo tick (1 ms) the position PID computes a
// desired current in Goal Current units (2.69 mA) from the position error e in ticks
// (2 pi / 4096 rad) and its change per tick,
//     I_units = (P_TBL / 128) e + (D_TBL / 16) (e_k - e_k-1),
// clips it to Goal Current, and the current loop makes that current; torque = kt I. So
//     kp = kt * 2.69e-3 A * (P_TBL / 128) * 4096 / (2 pi)            N m/rad
//     kd = kt * 2.69e-3 A * (D_TBL / 16) * 4096 / (2 pi) * 1e-3 s    N m s/rad
// ROBOTIS does not publish the output units of the loop (§5.4), so these constants are a model:
// the configuration can replace them (servo_pd.kp_per_p_tbl, kd_per_d_tbl) after measuring.

#include <cstdint>

namespace imp::arm_bridge {

inline constexpr double kAmpsPerCurrentUnit = 2.69e-3;  // Goal/Present Current, XM430-W350
inline constexpr double kTicksPerRad = 4096.0 / 6.283185307179586;
inline constexpr double kServoTickS = 1e-3;              // the model's PID sample time
inline constexpr std::uint16_t kMaxGainTbl = 16383;      // every gain register's range

struct ServoGainScale {
  double kp_per_p_tbl;  // N m/rad per Position P Gain unit
  double kd_per_d_tbl;  // N m s/rad per Position D Gain unit
};

/// The model's scale for torque constant `kt` (N m/A); a nonzero override replaces its part.
ServoGainScale servo_gain_scale(double kt, double kp_override = 0.0, double kd_override = 0.0);

/// Register value for a gain: round(gain / per_tbl), clamped to 0..16383 (negative -> 0).
std::uint16_t gain_to_tbl(double gain, double per_tbl);
double tbl_to_gain(std::uint16_t tbl, double per_tbl);

}  // namespace imp::arm_bridge
