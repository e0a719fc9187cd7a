// The two controllers, one joint at a time.
#include "imp/arm_bridge/controllers.hpp"

#include <gtest/gtest.h>

namespace imp::arm_bridge {
namespace {

JointConfig joint() {
  JointConfig j;
  j.min_rad = -1;
  j.max_rad = 1;
  j.velocity_limit = 2;
  j.current_limit_a = 1;
  return j;
}

TEST(HostTorque, IsASpringAndADamperInCurrent) {
  JointReading r;
  r.position_rad = 0.1;
  r.velocity_rad_s = 0.5;
  JointCommand c{0.3, 0.0, 4.0, 0.2, 10.0};
  const JointOutput o = host_torque_output(r, c, joint(), 0.05, 2.0);
  // tau = 4 (0.3 - 0.1) + 0.2 (0 - 0.5) = 0.7 N m -> 0.35 A
  EXPECT_NEAR(o.goal.current_a, 0.35, 1e-12);
  EXPECT_FALSE(o.clamped);
}

TEST(HostTorque, TheTorqueLimitCapsIt) {
  JointReading r;
  JointCommand c{0.5, 0.0, 10.0, 0.0, 0.4};
  const JointOutput o = host_torque_output(r, c, joint(), 0.05, 2.0);
  EXPECT_NEAR(o.goal.current_a, 0.2, 1e-12);
  EXPECT_TRUE(o.clamped);
}

TEST(ServoPd, WritesTheTargetTheGainRegistersAndTheCurrentCap) {
  JointReading r;
  JointCommand c{0.4, 0.0, 1.0, 0.01, 1.0};
  const ServoGainScale s{0.01, 0.001};
  const JointOutput o = servo_pd_output(r, c, joint(), 2.0, s);
  EXPECT_DOUBLE_EQ(o.goal.position_rad, 0.4);
  EXPECT_EQ(o.goal.position_p_tbl, 100);
  EXPECT_EQ(o.goal.position_d_tbl, 10);
  EXPECT_DOUBLE_EQ(o.goal.current_a, 0.5);
  r.velocity_rad_s = 3.0;  // too fast: hold where it is
  r.position_rad = 0.2;
  EXPECT_DOUBLE_EQ(servo_pd_output(r, c, joint(), 2.0, s).goal.position_rad, 0.2);
}

}  // namespace
}  // namespace imp::arm_bridge
