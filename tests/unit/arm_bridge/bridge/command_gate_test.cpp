// Safety rule: commands from an unknown commander, with a stale sequence number or with
// invalid content are ignored and counted.
#include "bridge_test_support.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace imp::arm_bridge::testing {
namespace {

TEST(BridgeCommandGate, UnknownCommanderIsIgnoredAndCounted) {
  FakeArm arm(2);
  ArmBridge bridge(two_joint_config(), arm);
  ASSERT_EQ(bridge.configure(), "");
  bridge.command(gains(1, 10, 1, Request::activate, "stranger"), 0.0);
  bridge.cycle(0.0);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::inactive);
  EXPECT_EQ(bridge.status().counters.commands_unknown, 1u);
  EXPECT_EQ(bridge.status().counters.commands_accepted, 0u);
  Setpoint s{"stranger", 2, 0, {0.1, 0.1}, {}};
  bridge.setpoint(s, 0.0);
  EXPECT_EQ(bridge.status().counters.commands_unknown, 2u);
}

TEST(BridgeCommandGate, StaleSequenceNumbersAreIgnoredAndCountedPerCommander) {
  FakeArm arm(2);
  BridgeConfig cfg = two_joint_config();
  cfg.activation_ramp_s = 0;
  cfg.kp_rate = 1e5;
  ArmBridge bridge(cfg, arm);
  ASSERT_EQ(bridge.configure(), "");
  bridge.command(gains(10, 5, 1, Request::activate), 0.0);
  bridge.cycle(0.0);
  bridge.command(gains(10, 40, 1), 0.01);  // a duplicate
  bridge.command(gains(9, 40, 1), 0.01);   // older
  bridge.cycle(0.01);
  EXPECT_DOUBLE_EQ(bridge.applied_kp()[0], 5.0);
  EXPECT_EQ(bridge.status().counters.commands_stale, 2u);
  // Setpoints share the commander's sequence.
  bridge.setpoint(Setpoint{"learner", 8, 0, {0.5, 0.5}, {}}, 0.02);
  EXPECT_EQ(bridge.status().counters.commands_stale, 3u);
  // Another allowed commander has its own sequence.
  bridge.command(gains(1, 20, 1, Request::none, "operator"), 0.02);
  bridge.cycle(0.02);
  EXPECT_DOUBLE_EQ(bridge.applied_kp()[0], 20.0);
  EXPECT_EQ(bridge.status().counters.commands_accepted, 2u);
}

TEST(BridgeCommandGate, InvalidContentIsIgnoredAndCounted) {
  FakeArm arm(2);
  ArmBridge bridge(two_joint_config(), arm);
  ASSERT_EQ(bridge.configure(), "");
  std::uint64_t seq = 1;
  auto bad = [&](auto mutate) {
    ImpedanceCommand c = gains(seq++, 10, 1, Request::activate);
    mutate(c);
    bridge.command(c, 0.0);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bad([](ImpedanceCommand& c) { c.kp = {10}; });                     // wrong size
  bad([&](ImpedanceCommand& c) { c.kd = {1, nan}; });                // NaN
  bad([](ImpedanceCommand& c) { c.kp = {-1, 1}; });                  // negative gain
  bad([](ImpedanceCommand& c) { c.torque_limit = {}; });             // missing
  bad([](ImpedanceCommand& c) { c.q_target = {0, 0, 0}; });          // wrong size
  bad([](ImpedanceCommand& c) { c.q_reference = {0, 0, 0}; c.reference_period = 0.01; });
  bad([](ImpedanceCommand& c) { c.q_reference = {0, 0}; });          // no period
  bad([](ImpedanceCommand& c) { c.request = static_cast<Request>(7); });
  bridge.cycle(0.0);
  EXPECT_EQ(bridge.status().counters.commands_invalid, 8u);
  EXPECT_EQ(bridge.status().counters.commands_accepted, 0u);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::inactive);
  EXPECT_TRUE(arm.torque_calls.empty());
}

TEST(BridgeCommandGate, AReferenceIsFollowedRowByRowInTime) {
  FakeArm arm(2);
  BridgeConfig cfg = two_joint_config();
  cfg.joints[0].velocity_limit = 100;  // let the target follow the rows exactly
  ArmBridge bridge(cfg, arm);
  ASSERT_EQ(bridge.configure(), "");
  ImpedanceCommand c = gains(1, 10, 1, Request::activate);
  c.reference_period = 0.1;
  c.q_reference = {0.0, 0.0, 0.2, 0.0, 0.4, 0.0};
  bridge.command(c, 0.0);
  bridge.cycle(0.0);
  bridge.command(gains(2, 10, 1), 0.05);
  bridge.cycle(0.05);
  EXPECT_NEAR(bridge.state().q_target[0], 0.0, 1e-12);
  bridge.command(gains(3, 10, 1), 0.15);
  bridge.cycle(0.15);
  EXPECT_NEAR(bridge.state().q_target[0], 0.2, 1e-12);
  bridge.command(gains(4, 10, 1), 0.9);
  bridge.cycle(0.9);
  EXPECT_NEAR(bridge.state().q_target[0], 0.4, 1e-12);  // after the last row: stays there
}

}  // namespace
}  // namespace imp::arm_bridge::testing
