// The viewer's kinematics against real Bullet: the arm is stepped in a PhysicsWorld under
// gravity with random torques, and the tip and the energy computed from the world's joint
// angles and velocities must be PhysicsWorld's own.
#include "imp/physics/physics_world.hpp"
#include "imp/physics/scene_file.hpp"
#include "imp/viewer/arm_kinematics.hpp"

#include <gtest/gtest.h>

#include <random>

namespace {

using imp::physics::PhysicsWorld;
using imp::physics::Scene;

void check_against_bullet(const Scene& scene, double tolerance_m) {
  PhysicsWorld world(scene);
  const std::size_t arm = scene.learner_index();
  const auto& spec = scene.learner();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> torque(-1.0, 1.0);
  const double scale = spec.links[0].mass * 9.81 * spec.links[0].length;  // N m, the arm's size
  for (int step = 0; step < 400; ++step) {
    for (std::size_t j = 0; j < world.joint_count(arm); ++j) {
      world.add_joint_torque(arm, j, 0.5 * scale * torque(rng));
    }
    world.step(scene.timing.physics_dt());
    if (step % 50 != 49) continue;
    std::vector<double> q, qd;
    for (std::size_t j = 0; j < world.joint_count(arm); ++j) {
      q.push_back(world.q(arm, j));
      qd.push_back(world.qd(arm, j));
    }
    const auto points = imp::viewer::joint_points(spec, q);
    ASSERT_EQ(points.size(), q.size() + 2);
    const Eigen::Vector3d tip = world.end_effector(arm).position;
    EXPECT_LT((points.back() - tip).norm(), tolerance_m) << "step " << step;
    const double e = imp::viewer::mechanical_energy(spec, scene.gravity, q, qd);
    const double e_bullet = world.mechanical_energy(arm);
    EXPECT_NEAR(e, e_bullet, 1e-6 * (1.0 + std::abs(e_bullet))) << "step " << step;
  }
}

TEST(ViewerKinematics, TipAndEnergyAreBulletsForThePaperArm) {
  check_against_bullet(imp::physics::default_scene(), 1e-9);
}

TEST(ViewerKinematics, TipAndEnergyAreBulletsForTheOpenManipulatorScene) {
  check_against_bullet(imp::physics::load_scene(IMP_SOURCE_DIR "/deploy/scenes/openmanipulator-x.json"), 1e-9);
}

TEST(ViewerKinematics, AYawedArmWithAnotherAxisToo) {
  Scene scene = imp::physics::default_scene();
  scene.arms[0].base_yaw = 0.7;
  scene.arms[0].base_position = {1.0, -2.0, 0.5};
  scene.arms[0].joints[0].axis = Eigen::Vector3d(0, 0, 1);  // a turntable joint
  scene.arms[0].joints[0].lower = -3.0;
  scene.arms[0].joints[0].upper = 3.0;
  check_against_bullet(scene, 1e-9);
}

TEST(ViewerKinematics, PointsStartAtTheFootAndTheFirstJointIsOnThePedestal) {
  const Scene scene = imp::physics::default_scene();
  const auto p = imp::viewer::joint_points(scene.learner(), {0, 0, 0});
  EXPECT_TRUE(p[0].isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(p[1].isApprox(Eigen::Vector3d(0, 0, 3)));
  EXPECT_TRUE(p.back().isApprox(Eigen::Vector3d(0, 0, 18)));
  // Positive q tips the link towards +x (docs/scene-file.md).
  const auto bent = imp::viewer::joint_points(scene.learner(), {0.3, 0, 0});
  EXPECT_GT(bent[2].x(), 0.0);
}

TEST(ViewerKinematics, WrongSizesAndNonFiniteAnglesAreRejected) {
  const Scene scene = imp::physics::default_scene();
  EXPECT_THROW(imp::viewer::joint_points(scene.learner(), {0, 0}), std::invalid_argument);
  EXPECT_THROW(imp::viewer::joint_points(scene.learner(), {0, NAN, 0}), std::invalid_argument);
  EXPECT_THROW(imp::viewer::mechanical_energy(scene.learner(), scene.gravity, {0, 0, 0}, {0}),
               std::invalid_argument);
}

}  // namespace
