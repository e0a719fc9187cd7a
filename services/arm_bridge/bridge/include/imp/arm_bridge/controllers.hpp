#pragma once
// The two impedance controllers (docs/arm-bridge.md, "Modes"): each turns one joint's target,
// gains and measured state into what the servo is told this cycle. Both enforce the joint's
// current limit and brake a joint that moves faster than its velocity limit or pushes out of
// its position limits, whatever the gains say.

#include "imp/arm_bridge/arm_driver.hpp"
#include "imp/arm_bridge/bridge_config.hpp"
#include "imp/arm_bridge/servo_gains.hpp"

namespace imp::arm_bridge {

struct JointCommand {
  double q = 0.0;             // rad, already inside the limits with their margin
  double qd = 0.0;            // rad/s, already inside the velocity limit
  double kp = 0.0;            // N m/rad
  double kd = 0.0;            // N m s/rad
  double torque_limit = 0.0;  // N m, >= 0
};

struct JointOutput {
  JointGoal goal;
  bool clamped = false;  // a limit changed what the gains asked for
};

/// host_torque (mode 0): tau = kp (q* - q) + kd (qd* - qd), clamped to the torque limit; zero
/// if it would speed up a joint beyond its velocity limit or push it further outside its
/// position limits (with margin); goal current tau / kt, clamped to the current limit.
JointOutput host_torque_output(const JointReading& r, const JointCommand& c,
                               const JointConfig& joint, double margin, double kt);

/// servo_pd (mode 5): Goal Position q*, Position P/D registers from kp/kd, Goal Current (the
/// torque cap) = min(torque limit / kt, current limit); a joint faster than its velocity limit
/// is told to hold where it is (its D gain then brakes it).
JointOutput servo_pd_output(const JointReading& r, const JointCommand& c,
                            const JointConfig& joint, double kt, const ServoGainScale& scale);

}  // namespace imp::arm_bridge
