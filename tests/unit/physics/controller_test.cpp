// The joint servo and the interaction spring: pure logic, no physics engine.
#include "imp/physics/interaction.hpp"
#include "imp/physics/joint_servo.hpp"

#include <gtest/gtest.h>

namespace imp::physics {
namespace {

JointActuation pid(double kp, double ki, double kd, double limit) {
  JointActuation a;
  a.mode = ActuationMode::torque_pid;
  a.kp = kp;
  a.ki = ki;
  a.kd = kd;
  a.torque_limit = limit;
  return a;
}

TEST(JointServo, IsKpTimesErrorPlusKdTimesRateWithoutIntegral) {
  JointServo s;
  EXPECT_DOUBLE_EQ(s.update(pid(10, 0, 2, 1e9), 0.5, -1.0, 0.01), 10 * 0.5 + 2 * -1.0);
}

TEST(JointServo, IntegratesTheError) {
  JointServo s;
  s.update(pid(0, 4, 0, 1e9), 1.0, 0.0, 0.1);
  const double out = s.update(pid(0, 4, 0, 1e9), 1.0, 0.0, 0.1);
  EXPECT_NEAR(out, 4 * 0.2, 1e-12);
}

TEST(JointServo, ClampsTheOutputAndDoesNotWindUp) {
  JointServo s;
  const JointActuation a = pid(10, 10, 0, 5.0);
  for (int k = 0; k < 1000; ++k) EXPECT_LE(s.update(a, 2.0, 0.0, 0.01), 5.0);
  // The integral stopped growing while saturated: bounded by limit / ki.
  EXPECT_LE(s.integral() * a.ki, a.torque_limit + 1e-12);
  // When the error reverses, the output leaves saturation at once (no wound-up integral).
  EXPECT_LT(s.update(a, -1.0, 0.0, 0.01), 0.0);
}

TEST(JointServo, VelocityMotorModeBoundsTheTargetVelocity) {
  JointServo s;
  JointActuation a;
  a.mode = ActuationMode::velocity_motor;
  a.kp = 5;
  a.velocity_limit = 2.0;
  EXPECT_DOUBLE_EQ(s.update(a, 0.1, 0.0, 0.01), 0.5);
  EXPECT_DOUBLE_EQ(s.update(a, 10.0, 0.0, 0.01), 2.0);
}

TEST(JointServo, PassiveJointsGetNothing) {
  JointServo s;
  JointActuation a;
  a.mode = ActuationMode::none;
  a.kp = 100;
  EXPECT_EQ(s.update(a, 1.0, 1.0, 0.01), 0.0);
}

TEST(Spring, PullsTowardsThePartnerWithHookesEnergy) {
  const SpringState s = spring_between({0, 0, 0}, {0, 0, 0}, {3, 0, 4}, {0, 0, 0}, 2.0, 0.0, 0.0);
  EXPECT_NEAR(s.elongation, 5.0, 1e-12);
  EXPECT_NEAR(s.elastic_energy, 0.5 * 2.0 * 25.0, 1e-12);
  EXPECT_TRUE(s.force_on_self.isApprox(Eigen::Vector3d(6, 0, 8)));
}

TEST(Spring, RestLengthAndDampingActAlongTheSpring) {
  // Relative velocity has a component across the spring, which the damper must ignore.
  const SpringState s = spring_between({0, 0, 0}, {0, 0, 0}, {2, 0, 0}, {1, 5, 0}, 10.0, 3.0, 1.0);
  EXPECT_NEAR(s.elongation, 1.0, 1e-12);
  EXPECT_TRUE(s.force_on_self.isApprox(Eigen::Vector3d(10 * 1.0 + 3 * 1.0, 0, 0)));
}

}  // namespace
}  // namespace imp::physics
