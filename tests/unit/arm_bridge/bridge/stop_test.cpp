// Safety rules: e-stop (topic, signal) and a lost serial link turn torque off within one
// cycle; servo hardware errors stop the arm and are reported by name.
#include "bridge_test_support.hpp"

#include <gtest/gtest.h>

namespace imp::arm_bridge::testing {
namespace {

class BridgeStop : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(bridge.configure(), "");
    bridge.command(gains(seq++, 10, 1, Request::activate), t);
    bridge.cycle(t);
    ASSERT_EQ(bridge.lifecycle(), Lifecycle::active);
    ASSERT_TRUE(arm.torque);
  }
  void next_cycle() {
    t += kDt;
    bridge.command(gains(seq++, 10, 1), t);
    bridge.cycle(t);
  }
  FakeArm arm{2};
  ArmBridge bridge{two_joint_config(), arm};
  double t = 0;
  std::uint64_t seq = 1;
};

TEST_F(BridgeStop, EStopTurnsTorqueOffInTheSameCycleBeforeAnyWrite) {
  next_cycle();
  const std::size_t writes = arm.writes.size();
  const int reads = arm.reads;
  bridge.estop({"operator-1", true, "hand in the workspace"});
  next_cycle();
  EXPECT_FALSE(arm.torque);
  EXPECT_EQ(arm.torque_calls.back(), false);
  EXPECT_EQ(arm.writes.size(), writes);  // nothing written in the e-stop's cycle
  EXPECT_EQ(arm.reads, reads + 1);       // the state is still read and published
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::estop);
  EXPECT_TRUE(bridge.state().fault_flags & fault_bit::estop);
  EXPECT_EQ(bridge.status().estop_operator, "operator-1");
  EXPECT_NE(bridge.status().last_error.find("hand in the workspace"), std::string::npos);
}

TEST_F(BridgeStop, AfterReleaseTorqueStaysOffUntilANewActivation) {
  bridge.estop({"operator-1", true, ""});
  next_cycle();
  bridge.command(gains(seq++, 10, 1, Request::activate), t);  // refused while engaged
  next_cycle();
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::estop);
  EXPECT_FALSE(arm.torque);
  bridge.estop({"operator-1", false, ""});
  next_cycle();
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::inactive);
  EXPECT_FALSE(arm.torque);
  bridge.command(gains(seq++, 10, 1, Request::activate), t);
  next_cycle();
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::active);
  EXPECT_TRUE(arm.torque);
}

TEST_F(BridgeStop, ASignalTurnsTorqueOffImmediately) {
  bridge.stop("SIGTERM");
  EXPECT_FALSE(arm.torque);  // without waiting for a cycle
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::estop);
  const std::size_t writes = arm.writes.size();
  next_cycle();
  EXPECT_EQ(arm.writes.size(), writes);
}

TEST_F(BridgeStop, LostLinkTurnsTorqueOffInTheCycleOfTheNthFailedRead) {
  arm.fail_reads = 2;  // two failures (< 3): still active, nothing written meanwhile
  const std::size_t writes = arm.writes.size();
  next_cycle();
  next_cycle();
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::active);
  EXPECT_EQ(arm.writes.size(), writes);
  EXPECT_TRUE(bridge.state().fault_flags & fault_bit::read_failure);
  next_cycle();  // a success resets the count
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::active);
  arm.fail_reads = 100;
  next_cycle();
  next_cycle();
  EXPECT_TRUE(arm.torque);
  next_cycle();  // the third in a row
  EXPECT_FALSE(arm.torque);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::fault);
  EXPECT_TRUE(bridge.state().fault_flags & fault_bit::link_lost);
  ASSERT_EQ(bridge.status().faults.size(), 1u);
  EXPECT_NE(bridge.status().faults[0].find("servo 12 did not answer"), std::string::npos);
  EXPECT_EQ(bridge.status().counters.read_failures, 5u);
}

TEST_F(BridgeStop, AHardwareErrorStopsTheArmAndIsNamed) {
  next_cycle();
  arm.joint(1).hardware_error = 0x20 | 0x04;  // overload + overheating on the second servo
  next_cycle();
  EXPECT_FALSE(arm.torque);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::fault);
  ASSERT_EQ(bridge.status().faults.size(), 1u);
  EXPECT_EQ(bridge.status().faults[0], "joint j1 (id 12): overheating, overload");
  EXPECT_EQ(bridge.state().fault_flags & fault_bit::hardware_mask, 0x24u);
  // A fault is not cleared by a command: activation is refused.
  arm.joint(1).hardware_error = 0;
  bridge.command(gains(seq++, 10, 1, Request::activate), t);
  next_cycle();
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::fault);
  EXPECT_FALSE(arm.torque);
}

TEST(HardwareErrorNames, EveryBitHasItsName) {
  EXPECT_EQ(hardware_error_names(0x01), "input voltage");
  EXPECT_EQ(hardware_error_names(0x04), "overheating");
  EXPECT_EQ(hardware_error_names(0x08), "motor encoder");
  EXPECT_EQ(hardware_error_names(0x10), "electrical shock");
  EXPECT_EQ(hardware_error_names(0x20), "overload");
  EXPECT_EQ(hardware_error_names(0x00), "");
}

}  // namespace
}  // namespace imp::arm_bridge::testing
