#pragma once
// A small configuration and helpers shared by the bridge's unit tests.

#include "fake_arm.hpp"
#include "imp/arm_bridge/arm_bridge.hpp"

namespace imp::arm_bridge::testing {

inline BridgeConfig two_joint_config(DriveMode mode = DriveMode::host_torque) {
  BridgeConfig c;
  c.arm_id = "test-arm";
  c.device = "/dev/null";
  c.mode = mode;
  c.control_rate_hz = 100.0;
  c.torque_constant = 2.0;
  c.position_margin = 0.1;
  for (int i = 0; i < 2; ++i) {
    JointConfig j;
    j.name = "j" + std::to_string(i);
    j.servo_id = 11 + i;
    j.min_rad = -1.0;
    j.max_rad = 1.0;
    j.velocity_limit = 1.0;
    j.current_limit_a = 1.0;
    j.kp_max = 50.0;
    j.kd_max = 5.0;
    c.joints.push_back(j);
  }
  c.safe_kp = 2.0;
  c.safe_kd = 0.2;
  c.safe_torque_limit = 1.0;
  c.kp_rate = 10.0;  // per s: 0.1 per 10 ms cycle
  c.kd_rate = 1.0;
  c.activation_ramp_s = 0.5;
  c.hold_after_s = 0.1;
  c.torque_off_after_s = 0.5;
  c.bus_watchdog_s = 0.1;
  c.lost_link_reads = 3;
  c.allowed_commanders = {"learner", "operator"};
  return c;
}

inline ImpedanceCommand gains(std::uint64_t seq, double kp, double kd, Request req = Request::none,
                              std::string who = "learner") {
  ImpedanceCommand c;
  c.commander_id = std::move(who);
  c.sequence = seq;
  c.request = req;
  c.kp = {kp, kp};
  c.kd = {kd, kd};
  c.torque_limit = {1.5, 1.5};
  return c;
}

constexpr double kDt = 0.01;  // the test configuration's control period

}  // namespace imp::arm_bridge::testing
