// imp-physics' live arm (physics::LiveArm): the scene's arm as an ArmDriver, driven by the
// same bridge logic as the real servos. Real Bullet physics, no clock, no DDS.
#include "omx_config.hpp"
#include "imp/arm_bridge/arm_bridge.hpp"
#include "imp/physics/live_arm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace imp::arm_bridge::testing {
namespace {

physics::Scene omx_scene() { return physics::load_scene(source_file("deploy/scenes/openmanipulator-x.json")); }

physics::LiveArmOptions options() {
  physics::LiveArmOptions o;
  o.control_period = 0.01;
  o.physics_dt = 0.0005;
  return o;
}

TEST(LiveArm, WithTorqueOffTheArmFallsUnderGravity) {
  physics::Scene scene = omx_scene();
  scene.arms[0].joints[0].initial = 0.3;  // leaning: gravity pulls it further
  physics::LiveArm arm(scene, options());
  ASSERT_EQ(arm.configure(omx_config().driver_setup()), "");
  const double q0 = arm.read().joints[0].position_rad;
  for (int k = 0; k < 20; ++k) arm.read();
  const ArmReading r = arm.read();
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.joints[0].position_rad, q0 + 0.05);
  EXPECT_FALSE(r.joints[0].torque_enabled);
  EXPECT_NEAR(arm.time(), 0.22, 1e-9);  // each read is one control period
}

TEST(LiveArm, ServoPdHoldsTheTargetAndHostTorqueAppliesTheCurrent) {
  for (DriveMode mode : {DriveMode::servo_pd, DriveMode::host_torque}) {
    physics::LiveArm arm(omx_scene(), options());
    BridgeConfig cfg = omx_config(mode);
    cfg.activation_ramp_s = 0.2;
    cfg.kp_rate = 1000;
    cfg.safe_kd = 0.01;
    ArmBridge bridge(cfg, arm);
    ASSERT_EQ(bridge.configure(), "");
    std::uint64_t seq = 1;
    double t = 0;
    for (int k = 0; k < 300; ++k, t += 0.01) {
      ImpedanceCommand c;
      c.commander_id = "operator";
      c.sequence = seq++;
      c.request = k == 0 ? Request::activate : Request::none;
      c.kp = {mode == DriveMode::servo_pd ? 15.0 : 2.0, mode == DriveMode::servo_pd ? 15.0 : 2.0, 1.0};
      // host_torque at 100 Hz: kd dt / J must stay well below 1 for the light tip link.
      c.kd = mode == DriveMode::servo_pd ? std::vector<double>{0.05, 0.05, 0.02}
                                         : std::vector<double>{0.02, 0.02, 0.01};
      c.torque_limit = {2, 2, 2};
      c.q_target = {0.2, -0.2, 0.1};
      bridge.command(c, t);
      bridge.cycle(t);
    }
    ASSERT_EQ(bridge.lifecycle(), Lifecycle::active) << bridge.status().last_error;
    SCOPED_TRACE(mode == DriveMode::servo_pd ? "servo_pd" : "host_torque");
    EXPECT_NEAR(bridge.state().q[0], 0.2, mode == DriveMode::servo_pd ? 0.05 : 0.15);
    EXPECT_NEAR(bridge.state().q[1], -0.2, mode == DriveMode::servo_pd ? 0.05 : 0.15);
    EXPECT_NEAR(bridge.state().qd[0], 0.0, mode == DriveMode::servo_pd ? 0.05 : 0.3);  // host: lightly damped
    EXPECT_TRUE(bridge.state().torque_enabled);
  }
}

TEST(LiveArm, AHardwareErrorStopsItAsOnTheRealArm) {
  physics::LiveArm arm(omx_scene(), options());
  ArmBridge bridge(omx_config(), arm);
  ASSERT_EQ(bridge.configure(), "");
  ImpedanceCommand c;
  c.commander_id = "operator";
  c.sequence = 1;
  c.request = Request::activate;
  c.kp = {5, 5, 5};
  c.kd = {0.1, 0.1, 0.1};
  c.torque_limit = {1, 1, 1};
  bridge.command(c, 0.0);
  bridge.cycle(0.0);
  ASSERT_EQ(bridge.lifecycle(), Lifecycle::active);
  arm.raise_hardware_error(1, 0x04);
  bridge.cycle(0.01);
  EXPECT_EQ(bridge.lifecycle(), Lifecycle::fault);
  ASSERT_EQ(bridge.status().faults.size(), 1u);
  EXPECT_EQ(bridge.status().faults[0], "joint joint3 (id 2): overheating");
}

TEST(LiveArm, TheSameInputsGiveBitIdenticalStates) {
  auto run = [] {
    physics::LiveArm arm(omx_scene(), options());
    ArmBridge bridge(omx_config(DriveMode::host_torque), arm);
    EXPECT_EQ(bridge.configure(), "");
    std::vector<double> out;
    for (int k = 0; k < 100; ++k) {
      ImpedanceCommand c;
      c.commander_id = "operator";
      c.sequence = static_cast<std::uint64_t>(k + 1);
      c.request = k == 0 ? Request::activate : Request::none;
      c.kp = {3, 3, 1};
      c.kd = {0.03, 0.03, 0.01};
      c.torque_limit = {1, 1, 1};
      c.q_target = {0.3 * std::sin(k * 0.05), 0.0, 0.1};
      bridge.command(c, k * 0.01);
      const StateSample& s = bridge.cycle(k * 0.01);
      out.insert(out.end(), s.q.begin(), s.q.end());
    }
    return out;
  };
  const std::vector<double> a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << i;  // bit for bit
}

// The partner (LiveArmOptions::partner_path): the scene's spring_to_path partner on a path that
// moves along x, as in an episode.
physics::LiveArmOptions with_path() {
  physics::LiveArmOptions o = options();
  o.partner_path = [](double t, Eigen::Vector3d& p, Eigen::Vector3d& v) {
    p = Eigen::Vector3d(0.25 + 0.05 * t, 0.0, 0.15);
    v = Eigen::Vector3d(0.05, 0.0, 0.0);
  };
  return o;
}

TEST(LiveArm, APartnerPathPullsTheEndEffectorThroughTheScenesSpring) {
  const physics::Scene scene = omx_scene();  // spring_to_path, k 20 N/m, c 0.5 N s/m
  physics::LiveArm free(scene, options()), coupled(scene, with_path());
  ASSERT_EQ(free.configure(omx_config().driver_setup()), "");
  ASSERT_EQ(coupled.configure(omx_config().driver_setup()), "");
  EXPECT_EQ(free.partner().kind, 0);  // no path, no partner, whatever the scene says
  for (int k = 0; k < 50; ++k) {
    ASSERT_TRUE(free.read().ok);
    ASSERT_TRUE(coupled.read().ok);
  }
  const physics::LivePartner& p = coupled.partner();
  EXPECT_EQ(p.kind, 1);
  EXPECT_DOUBLE_EQ(p.time, coupled.time());
  EXPECT_EQ(p.path, Eigen::Vector3d(0.25 + 0.05 * coupled.time(), 0.0, 0.15));  // the path's clock
  EXPECT_EQ(p.position, p.path);  // no body: the spring ends on the path point
  const auto ee = coupled.world().end_effector(0);
  EXPECT_EQ(p.anchor, ee.position);
  // Rest length 0: F = k (p - x) + c (v - xd), E = k |p - x|^2 / 2.
  const Eigen::Vector3d expected = 20.0 * (p.position - ee.position) + 0.5 * (p.velocity - ee.velocity);
  EXPECT_LT((p.force - expected).norm(), 1e-12);
  EXPECT_NEAR(p.spring_energy, 10.0 * (p.position - ee.position).squaredNorm(), 1e-12);
  // The spring acted: the tip is nearer the path than the free (torque-off) arm's.
  const double d_free = (free.world().end_effector(0).position - p.path).norm();
  const double d_coupled = (ee.position - p.path).norm();
  EXPECT_LT(d_coupled, d_free - 0.01) << d_coupled << " vs " << d_free;
}

TEST(LiveArm, APartnerWithABodyStartsOnThePathAndLagsIt) {
  physics::Scene scene = omx_scene();
  scene.partner.body = {0.5, 50.0, 2.0};  // kg, N/m, N s/m
  physics::LiveArm arm(scene, with_path());
  EXPECT_EQ(arm.partner().kind, 2);
  EXPECT_EQ(arm.partner().position, Eigen::Vector3d(0.25, 0.0, 0.15));  // on the path at t = 0
  ASSERT_EQ(arm.configure(omx_config().driver_setup()), "");
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(arm.read().ok);
  const physics::LivePartner& p = arm.partner();
  EXPECT_GT((p.position - p.path).norm(), 1e-4);  // pulled by the arm, driven by the path
  EXPECT_LT((p.position - p.path).norm(), 0.1);
  EXPECT_EQ(p.anchor, arm.world().end_effector(0).position);
}

TEST(LiveArm, APartnerPathNeedsASpringToPathScene) {
  physics::Scene scene = omx_scene();
  scene.partner.type = physics::PartnerType::none;
  try {
    physics::LiveArm arm(scene, with_path());
    FAIL() << "accepted a path for a scene without a spring_to_path partner";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("spring_to_path, it is none"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace imp::arm_bridge::testing
