// Physical properties of the Bullet model, checked against closed-form mechanics:
// pendulum period, energy drift against the time step, P-control statics, joint limits.
#include "imp/physics/physics_world.hpp"
#include "imp/physics/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace imp::physics {
namespace {

// One link of length L and mass m on a pedestal of height 0, passive joint without limits
// that could be reached. With gravity along +z the link (pointing up at q = 0) hangs.
Scene single_link(double length, double mass, double width, const Eigen::Vector3d& gravity) {
  Scene s;
  s.gravity = gravity;
  ArmSpec arm;
  arm.name = "pendulum";
  arm.base_height = 0.0;
  LinkSpec link;
  link.name = "L0";
  link.length = length;
  link.mass = mass;
  link.width = width;
  arm.links.push_back(link);
  JointSpec joint;
  joint.name = "J0";
  joint.lower = -3.0;
  joint.upper = 3.0;
  joint.actuation.mode = ActuationMode::none;
  arm.joints.push_back(joint);
  s.arms.push_back(arm);
  return s;
}

// Times of the upward zero crossings of q, linearly interpolated between steps.
std::vector<double> upward_crossings(PhysicsWorld& world, double dt, double duration) {
  std::vector<double> crossings;
  double prev = world.q(0, 0);
  const auto steps = static_cast<std::size_t>(duration / dt);
  for (std::size_t k = 1; k <= steps; ++k) {
    world.step(dt);
    const double q = world.q(0, 0);
    if (prev < 0.0 && q >= 0.0) {
      crossings.push_back((static_cast<double>(k) - q / (q - prev)) * dt);
    }
    prev = q;
  }
  return crossings;
}

TEST(Pendulum, SmallOscillationPeriodMatchesTheCompoundPendulum) {
  const double L = 1.0, m = 1.0, w = 0.05, g = 9.81;
  Scene scene = single_link(L, m, w, {0.0, 0.0, g});
  scene.arms[0].joints[0].initial = 0.02;  // rad: small amplitude (period error ~ theta^2/16)
  PhysicsWorld world(scene);
  const double inertia = m * (w * w + L * L) / 12.0 + m * (L / 2) * (L / 2);  // about the pivot
  const double expected = 2.0 * M_PI * std::sqrt(inertia / (m * g * (L / 2)));

  const std::vector<double> c = upward_crossings(world, 1.0 / 240.0, 6.0 * expected);
  ASSERT_GE(c.size(), 5u);
  const double measured = (c.back() - c.front()) / static_cast<double>(c.size() - 1);
  // Measured here: 0.03% off at dt = 1/240 s (semi-implicit Euler shortens the period slightly).
  EXPECT_NEAR(measured, expected, 0.01 * expected);
}

// Largest |E(t) - E(0)| of the passive 3-link arm hanging under gravity, over `duration`.
double energy_drift(double dt, double duration) {
  Scene scene = default_scene();
  scene.gravity = {0.0, 0.0, 9.81};  // hangs from the pedestal: no joint limit is reached
  ArmSpec& arm = scene.arms[0];
  const double initial[3] = {0.4, -0.3, 0.2};
  for (int i = 0; i < 3; ++i) {
    arm.joints[i].actuation.mode = ActuationMode::none;
    arm.joints[i].initial = initial[i];
  }
  PhysicsWorld world(scene);
  const double e0 = world.mechanical_energy(0);
  double drift = 0.0;
  const auto steps = static_cast<std::size_t>(duration / dt);
  for (std::size_t k = 0; k < steps; ++k) {
    world.step(dt);
    drift = std::max(drift, std::fabs(world.mechanical_energy(0) - e0));
    for (int j = 0; j < 3; ++j) {
      EXPECT_FALSE(world.limit_active(0, j)) << "a limit acted: the drift would not be passive";
    }
  }
  return drift;
}

TEST(PassiveArm, EnergyDriftsLessAtASmallerTimeStep) {
  const double coarse = energy_drift(1.0 / 240.0, 3.0);
  const double fine = energy_drift(1.0 / 960.0, 3.0);
  // Semi-implicit Euler: the energy error is O(dt); measured here the drift shrinks ~4x for
  // a 4x smaller step. Demand at least 2x.
  EXPECT_GT(coarse, 0.0);
  EXPECT_LT(fine, 0.5 * coarse) << "coarse " << coarse << " J, fine " << fine << " J";
}

TEST(POnlyJoint, SettlesAtTheDeflectionStaticsPredicts) {
  // Gravity along +x pulls the upright link sideways: kp (0 - q) + m g d cos(q) = 0.
  const double L = 1.0, m = 1.0, g = 9.81, kp = 100.0;
  Scene scene = single_link(L, m, 0.05, {g, 0.0, 0.0});
  JointSpec& joint = scene.arms[0].joints[0];
  joint.actuation.mode = ActuationMode::torque_pid;
  joint.actuation.kp = kp;
  joint.actuation.ki = 0.0;
  joint.actuation.kd = 0.0;
  joint.damping = 2.0;  // viscous friction lets it settle without a D term
  PhysicsWorld world(scene);
  const double dt = 1.0 / 240.0;
  for (int k = 0; k < 240 * 10; ++k) {
    world.add_joint_torque(0, 0, kp * (0.0 - world.q(0, 0)));
    world.step(dt);
  }
  double predicted = 0.0;
  for (int i = 0; i < 50; ++i) predicted = m * g * (L / 2) * std::cos(predicted) / kp;
  // Measured here: |error| < 1e-9 rad after 10 s.
  EXPECT_NEAR(world.q(0, 0), predicted, 1e-6);
  EXPECT_NEAR(world.qd(0, 0), 0.0, 1e-6);
}

TEST(JointLimits, HoldAPassiveArmFallingOntoThem) {
  Scene scene = default_scene();
  ArmSpec& arm = scene.arms[0];
  for (auto& j : arm.joints) j.actuation.mode = ActuationMode::none;
  arm.joints[0].initial = 1.2;  // falls to +pi/2 under gravity
  PhysicsWorld world(scene);
  double worst = 0.0;
  bool hit = false;
  for (int k = 0; k < 240 * 6; ++k) {
    world.step(1.0 / 240.0);
    for (std::size_t j = 0; j < 3; ++j) {
      const double q = world.q(0, j);
      worst = std::max({worst, q - arm.joints[j].upper, arm.joints[j].lower - q});
      hit = hit || world.limit_active(0, j);
    }
  }
  EXPECT_TRUE(hit);
  // Measured here: at most ~2e-3 rad past a limit while the arm lands on it.
  EXPECT_LT(worst, 0.02);
}

}  // namespace
}  // namespace imp::physics
