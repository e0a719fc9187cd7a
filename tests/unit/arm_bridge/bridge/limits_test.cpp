// Safety rules: joint position limits with a margin, velocity and current limits, whatever
// the command says; a rate limit on kp and kd.
#include "bridge_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::arm_bridge::testing {
namespace {

// An active bridge (ramp over) on the fake arm.
void activate(ArmBridge& bridge, double& t, std::uint64_t& seq) {
  ASSERT_EQ(bridge.configure(), "");
  bridge.command(gains(seq++, 0, 0, Request::activate), t);
  bridge.cycle(t);
  ASSERT_EQ(bridge.lifecycle(), Lifecycle::active);
}

TEST(BridgeLimits, TargetsStayInsideThePositionLimitsWithTheirMargin) {
  FakeArm arm(2);
  ArmBridge bridge(two_joint_config(), arm);
  double t = 0;
  std::uint64_t seq = 1;
  activate(bridge, t, seq);
  for (int k = 0; k < 400; ++k) {
    t += kDt;
    ImpedanceCommand c = gains(seq++, 10, 1);
    c.q_target = {5.0, -7.0};  // far outside [-1, 1]
    bridge.command(c, t);
    bridge.cycle(t);
    EXPECT_LE(bridge.state().q_target[0], 0.9 + 1e-12);
    EXPECT_GE(bridge.state().q_target[1], -0.9 - 1e-12);
  }
  EXPECT_NEAR(bridge.state().q_target[0], 0.9, 1e-12);
  EXPECT_NEAR(bridge.state().q_target[1], -0.9, 1e-12);
  EXPECT_GT(bridge.status().counters.clamps, 0u);
  EXPECT_TRUE(bridge.state().fault_flags & fault_bit::limit_clamp);
}

TEST(BridgeLimits, NoTorquePushesAJointFurtherOutsideItsLimits) {
  FakeArm arm(2);
  ArmBridge bridge(two_joint_config(), arm);
  double t = 0;
  std::uint64_t seq = 1;
  activate(bridge, t, seq);
  arm.joint(0).position_rad = 0.95;  // inside the margin zone at the top
  for (int k = 0; k < 100; ++k) {
    t += kDt;
    ImpedanceCommand c = gains(seq++, 10, 1);
    c.qd_target = {1.0, 0.0};  // damping would push it up
    c.q_target = {0.9, 0.0};
    bridge.command(c, t);
    bridge.cycle(t);
    EXPECT_LE(arm.writes.back()[0].current_a, 0.0);
  }
}

TEST(BridgeLimits, CurrentNeverExceedsTheJointLimitWhateverTheTorqueLimitAsked) {
  for (DriveMode mode : {DriveMode::host_torque, DriveMode::servo_pd}) {
    FakeArm arm(2);
    BridgeConfig cfg = two_joint_config(mode);
    cfg.activation_ramp_s = 0;
    cfg.kp_rate = 1e4;
    ArmBridge bridge(cfg, arm);
    double t = 0;
    std::uint64_t seq = 1;
    activate(bridge, t, seq);
    arm.joint(0).position_rad = -0.8;
    for (int k = 0; k < 50; ++k) {
      t += kDt;
      ImpedanceCommand c = gains(seq++, 50, 5);
      c.torque_limit = {100.0, 100.0};  // 50 A at kt = 2
      c.q_target = {0.8, 0.0};
      bridge.command(c, t);
      bridge.cycle(t);
      EXPECT_LE(std::abs(arm.writes.back()[0].current_a), 1.0 + 1e-12);
    }
    EXPECT_NEAR(std::abs(arm.writes.back()[0].current_a), 1.0, 1e-12);
  }
}

TEST(BridgeLimits, ATooFastJointIsBrakedNotDriven) {
  FakeArm arm(2);
  BridgeConfig cfg = two_joint_config();
  cfg.activation_ramp_s = 0;
  cfg.safe_kd = 0;  // no damping that would brake it anyway: only the velocity rule acts
  ArmBridge bridge(cfg, arm);
  double t = 0;
  std::uint64_t seq = 1;
  activate(bridge, t, seq);
  arm.joint(0).velocity_rad_s = 3.0;  // limit 1 rad/s
  arm.joint(0).position_rad = 0.0;
  t += kDt;
  ImpedanceCommand c = gains(seq++, 10, 0);
  c.q_target = {0.5, 0.0};
  bridge.command(c, t);
  bridge.cycle(t);
  EXPECT_LE(arm.writes.back()[0].current_a, 0.0);  // never accelerating it further
  // Velocity targets are clamped as well.
  EXPECT_TRUE(bridge.state().fault_flags & fault_bit::limit_clamp);
}

TEST(BridgeLimits, GainsAreClampedToTheJointMaximum) {
  FakeArm arm(2);
  BridgeConfig cfg = two_joint_config();
  cfg.activation_ramp_s = 0;
  cfg.kp_rate = 1e5;
  cfg.kd_rate = 1e5;
  ArmBridge bridge(cfg, arm);
  double t = 0;
  std::uint64_t seq = 1;
  activate(bridge, t, seq);
  t += kDt;
  bridge.command(gains(seq++, 1e6, 1e6), t);
  bridge.cycle(t);
  EXPECT_DOUBLE_EQ(bridge.applied_kp()[0], 50.0);
  EXPECT_DOUBLE_EQ(bridge.applied_kd()[0], 5.0);
}

TEST(BridgeLimits, KpAndKdChangeNoFasterThanTheirRateLimit) {
  FakeArm arm(2);
  BridgeConfig cfg = two_joint_config();
  cfg.activation_ramp_s = 0;  // isolate the rate limit from the activation ramp
  ArmBridge bridge(cfg, arm);
  double t = 0;
  std::uint64_t seq = 1;
  activate(bridge, t, seq);
  // Step up to kp 40, kd 4, then down to 0: each cycle changes them by at most rate x dt.
  double kp = bridge.applied_kp()[0], kd = bridge.applied_kd()[0];
  int cycles_to_top = 0;
  for (int k = 0; k < 950; ++k) {
    t += kDt;
    const bool up = k < 500;
    bridge.command(gains(seq++, up ? 40 : 0, up ? 4 : 0), t);
    bridge.cycle(t);
    EXPECT_LE(std::abs(bridge.applied_kp()[0] - kp), 10.0 * kDt + 1e-9);
    EXPECT_LE(std::abs(bridge.applied_kd()[0] - kd), 1.0 * kDt + 1e-9);
    kp = bridge.applied_kp()[0];
    kd = bridge.applied_kd()[0];
    if (up && kp < 40 - 1e-9) ++cycles_to_top;
  }
  EXPECT_NEAR(cycles_to_top, 380, 2);  // from the safe 2 to 40 N m/rad at 10 N m/rad/s
  EXPECT_NEAR(kp, 0.0, 1e-9);
}

}  // namespace
}  // namespace imp::arm_bridge::testing
