// Safety rules: the command watchdog (no valid command within the deadline: hold the present
// posture with safe gains, torque off after the second timeout); the servos' Bus Watchdog is
// configured as the last line of defence.
#include "bridge_test_support.hpp"

#include <gtest/gtest.h>

namespace imp::arm_bridge::testing {
namespace {

TEST(BridgeWatchdog, SilenceHoldsThePostureWithSafeGainsThenTurnsTorqueOff) {
  FakeArm arm(2);
  BridgeConfig cfg = two_joint_config();
  cfg.activation_ramp_s = 0;
  cfg.kp_rate = 1e4;
  cfg.kd_rate = 1e4;
  ArmBridge bridge(cfg, arm);
  ASSERT_EQ(bridge.configure(), "");
  double t = 0;
  std::uint64_t seq = 1;
  bridge.command(gains(seq++, 30, 3, Request::activate), t);
  bridge.cycle(t);
  for (int k = 0; k < 20; ++k) {  // commands at the control rate
    t += kDt;
    ImpedanceCommand c = gains(seq++, 30, 3);
    c.q_target = {0.5, 0.5};
    bridge.command(c, t);
    bridge.cycle(t);
  }
  EXPECT_DOUBLE_EQ(bridge.applied_kp()[0], 30.0);
  arm.joint(0).position_rad = 0.12;  // where the arm is when the commands stop
  arm.joint(1).position_rad = -0.07;
  const double last_command = t;

  // Silence: within hold_after_s nothing changes; after it the posture is held with safe gains.
  while (t + kDt < last_command + 0.1 - 1e-6) {
    t += kDt;
    bridge.cycle(t);
    EXPECT_FALSE(bridge.state().fault_flags & fault_bit::watchdog_hold);
  }
  t += 2 * kDt;
  bridge.cycle(t);
  EXPECT_TRUE(bridge.state().fault_flags & fault_bit::watchdog_hold);
  EXPECT_EQ(bridge.status().counters.watchdog_holds, 1u);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::active);
  EXPECT_TRUE(arm.torque);
  for (int k = 0; k < 10; ++k) {
    t += kDt;
    bridge.cycle(t);
  }
  EXPECT_DOUBLE_EQ(bridge.applied_kp()[0], cfg.safe_kp);
  EXPECT_DOUBLE_EQ(bridge.applied_kd()[0], cfg.safe_kd);
  EXPECT_NEAR(bridge.state().q_target[0], 0.12, 1e-12);
  EXPECT_NEAR(bridge.state().q_target[1], -0.07, 1e-12);

  // Second timeout: torque off, back to inactive; it takes a new activation to move again.
  while (t < last_command + 0.5 + kDt) {
    t += kDt;
    bridge.cycle(t);
  }
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::inactive);
  EXPECT_FALSE(arm.torque);
  EXPECT_EQ(arm.torque_calls.back(), false);
  EXPECT_NE(bridge.status().last_error.find("watchdog"), std::string::npos);
}

TEST(BridgeWatchdog, AValidCommandEndsTheHold) {
  FakeArm arm(2);
  ArmBridge bridge(two_joint_config(), arm);
  ASSERT_EQ(bridge.configure(), "");
  bridge.command(gains(1, 10, 1, Request::activate), 0.0);
  bridge.cycle(0.0);
  bridge.cycle(0.2);
  EXPECT_TRUE(bridge.state().fault_flags & fault_bit::watchdog_hold);
  bridge.command(gains(2, 10, 1), 0.21);
  bridge.cycle(0.21);
  EXPECT_FALSE(bridge.state().fault_flags & fault_bit::watchdog_hold);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::active);
}

TEST(BridgeWatchdog, IgnoredCommandsDoNotFeedTheWatchdog) {
  FakeArm arm(2);
  ArmBridge bridge(two_joint_config(), arm);
  ASSERT_EQ(bridge.configure(), "");
  bridge.command(gains(1, 10, 1, Request::activate), 0.0);
  bridge.cycle(0.0);
  for (int k = 1; k <= 60; ++k) {  // an unknown commander keeps talking
    const double t = k * kDt;
    bridge.command(gains(static_cast<std::uint64_t>(100 + k), 10, 1, Request::none, "intruder"), t);
    bridge.cycle(t);
  }
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::inactive);
  EXPECT_EQ(bridge.status().counters.commands_unknown, 60u);
}

TEST(BridgeWatchdog, TheServosBusWatchdogIsConfiguredAsTheLastLineOfDefence) {
  FakeArm arm(2);
  BridgeConfig cfg = two_joint_config();
  cfg.bus_watchdog_s = 0.24;
  ArmBridge bridge(cfg, arm);
  ASSERT_EQ(bridge.configure(), "");
  EXPECT_DOUBLE_EQ(arm.setup.bus_watchdog_s, 0.24);
  EXPECT_EQ(arm.configures, 1);
}

}  // namespace
}  // namespace imp::arm_bridge::testing
