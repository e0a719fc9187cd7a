// Safety rules: torque stays off until an explicit activation; activation ramps from the
// present posture (no jump).
#include "bridge_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::arm_bridge::testing {
namespace {

TEST(BridgeLifecycle, ConfigureSetsUpTheServosWithTorqueOff) {
  FakeArm arm(2);
  ArmBridge bridge(two_joint_config(), arm);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::unconfigured);
  ASSERT_EQ(bridge.configure(), "");
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::inactive);
  EXPECT_EQ(arm.setup.mode, DriveMode::host_torque);
  EXPECT_DOUBLE_EQ(arm.setup.bus_watchdog_s, 0.1);
  ASSERT_EQ(arm.setup.current_limit_a.size(), 2u);
  EXPECT_DOUBLE_EQ(arm.setup.min_position_rad[1], -1.0);
  EXPECT_TRUE(arm.torque_calls.empty());
}

TEST(BridgeLifecycle, AFailedConfigureStaysUnconfiguredAndNeverTouchesTorque) {
  FakeArm arm(2);
  arm.configure_error = "ping: servo 12 did not answer";
  ArmBridge bridge(two_joint_config(), arm);
  EXPECT_EQ(bridge.configure(), "ping: servo 12 did not answer");
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::unconfigured);
  bridge.command(gains(1, 10, 1, Request::activate), 0.0);
  bridge.cycle(0.0);
  EXPECT_TRUE(arm.torque_calls.empty());
  EXPECT_TRUE(arm.writes.empty());
}

TEST(BridgeLifecycle, TorqueStaysOffUntilAnExplicitActivation) {
  FakeArm arm(2);
  ArmBridge bridge(two_joint_config(), arm);
  ASSERT_EQ(bridge.configure(), "");
  // Valid commands with gains and targets, but no activation request: nothing is written.
  for (int k = 0; k < 50; ++k) {
    ImpedanceCommand c = gains(static_cast<std::uint64_t>(k + 1), 20, 1);
    c.q_target = {0.5, -0.5};
    bridge.command(c, k * kDt);
    bridge.cycle(k * kDt);
  }
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::inactive);
  EXPECT_TRUE(arm.torque_calls.empty());
  EXPECT_TRUE(arm.writes.empty());
  EXPECT_FALSE(bridge.state().torque_enabled);

  bridge.command(gains(100, 20, 1, Request::activate), 0.5);
  bridge.cycle(0.5);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::active);
  ASSERT_EQ(arm.torque_calls.size(), 1u);
  EXPECT_TRUE(arm.torque_calls[0]);
}

TEST(BridgeLifecycle, ActivationRampsFromThePresentPostureWithoutAJump) {
  for (DriveMode mode : {DriveMode::host_torque, DriveMode::servo_pd}) {
    FakeArm arm(2);
    arm.joint(0).position_rad = 0.3;
    arm.joint(1).position_rad = -0.2;
    ArmBridge bridge(two_joint_config(mode), arm);
    ASSERT_EQ(bridge.configure(), "");
    bridge.cycle(0.0);
    // Asks for a far target and stiff gains at once.
    ImpedanceCommand c = gains(1, 40, 2, Request::activate);
    c.q_target = {-0.8, 0.8};
    bridge.command(c, 0.01);
    bridge.cycle(0.01);
    ASSERT_EQ(bridge.lifecycle(), Lifecycle::active);
    // The goals written before torque went on were the present posture with zero effort.
    ASSERT_GE(arm.writes.size(), 1u);
    EXPECT_FALSE(arm.writes_with_torque[0]);
    EXPECT_DOUBLE_EQ(arm.writes[0][0].position_rad, 0.3);
    EXPECT_DOUBLE_EQ(arm.writes[0][1].position_rad, -0.2);
    EXPECT_DOUBLE_EQ(arm.writes[0][0].current_a, 0.0);
    EXPECT_EQ(arm.writes[0][0].position_p_tbl, 0);

    // Afterwards (arm still at its posture) targets move by at most v_max dt per cycle and the
    // applied gains grow gradually (rate limit x ramp).
    // The effective gain goes from the safe gain to the rate-limited one as the ramp goes from 0
    // to 1 over 0.5 s, so per cycle it grows by at most rate dt + kp dt / ramp time.
    double last_q0 = bridge.state().q_target[0], last_kp = bridge.effective_kp()[0];
    EXPECT_DOUBLE_EQ(last_kp, 2.0);  // the safe gain: with the target at the posture, no torque
    double last_applied = bridge.applied_kp()[0];
    EXPECT_LE(std::abs(last_q0 - 0.3), 1.0 * kDt + 1e-12);
    for (int k = 2; k < 200; ++k) {
      bridge.command(gains(static_cast<std::uint64_t>(k), 40, 2), k * kDt);
      bridge.cycle(k * kDt);
      const double q0 = bridge.state().q_target[0];
      EXPECT_LE(std::abs(q0 - last_q0), 1.0 * kDt + 1e-12) << "cycle " << k;
      EXPECT_LE(bridge.applied_kp()[0] - last_applied, 10.0 * kDt + 1e-9) << "cycle " << k;
      const double kp = bridge.effective_kp()[0];
      EXPECT_LE(kp - last_kp, 10.0 * kDt + 40.0 * kDt / 0.5 + 1e-9) << "cycle " << k;
      EXPECT_GE(kp, last_kp - 1e-12);
      last_q0 = q0;
      last_kp = kp;
      last_applied = bridge.applied_kp()[0];
    }
    EXPECT_NEAR(bridge.state().q_target[0], -0.8, 1e-9);
    EXPECT_DOUBLE_EQ(bridge.ramp_progress(), 1.0);
    // The first torque after activation is small: the effort ramps instead of jumping (safe
    // gain 2 N m/rad on a 0.01 rad step of the target).
    if (mode == DriveMode::host_torque) {
      EXPECT_LT(std::abs(arm.writes[1][0].current_a), 0.05);
    } else {
      const ServoGainScale scale = servo_gain_scale(2.0);
      EXPECT_LE(arm.writes[1][0].position_p_tbl, gain_to_tbl(2.0 + 10.0 * kDt, scale.kp_per_p_tbl));
    }
  }
}

TEST(BridgeLifecycle, DeactivateTurnsTorqueOffAndNeedsANewActivation) {
  FakeArm arm(2);
  ArmBridge bridge(two_joint_config(), arm);
  ASSERT_EQ(bridge.configure(), "");
  bridge.command(gains(1, 10, 1, Request::activate), 0.0);
  bridge.cycle(0.0);
  ASSERT_EQ(bridge.lifecycle(), Lifecycle::active);
  bridge.command(gains(2, 10, 1, Request::deactivate), 0.01);
  bridge.cycle(0.01);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::inactive);
  EXPECT_FALSE(arm.torque);
  const std::size_t writes = arm.writes.size();
  bridge.command(gains(3, 10, 1), 0.02);
  bridge.cycle(0.02);
  EXPECT_EQ(arm.writes.size(), writes);
}

}  // namespace
}  // namespace imp::arm_bridge::testing
