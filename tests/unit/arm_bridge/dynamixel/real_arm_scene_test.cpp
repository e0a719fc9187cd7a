// deploy/scenes/openmanipulator-x.json: it loads, runs an episode as `imp episode --scene` does
// (default random joint trajectory, the scene's own gains) without instability, and its limits
// are the servos' (facts sheet): joints inside 0..4095 ticks, torque limit = stall torque.
#include "imp/arm_emulator/emulated_bus.hpp"
#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/impedance.hpp"
#include "imp/physics/scene_file.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::physics {
namespace {

const std::string kScene = std::string(IMP_SOURCE_DIR) + "/deploy/scenes/openmanipulator-x.json";

TEST(RealArmScene, LoadsWithServoLimits) {
  const Scene scene = load_scene(kScene);
  const ArmSpec& arm = scene.learner();
  ASSERT_EQ(arm.joints.size(), 3u);
  for (const JointSpec& j : arm.joints) {
    EXPECT_GT(j.lower, -M_PI);
    EXPECT_LT(j.upper, M_PI);  // inside the servo's one-turn range (tick 0..4095)
    EXPECT_DOUBLE_EQ(j.actuation.torque_limit, 4.1);  // XM430-W350 stall torque at 12 V
  }
  EXPECT_EQ(scene.partner.type, PartnerType::spring_to_path);
}

TEST(RealArmScene, AnEpisodeRunsStablyAndTheSpringTransfersEnergy) {
  const Scene scene = load_scene(kScene);
  // The trajectory docs/arm-bridge-emulator.md gives for this scene: random joint targets, a
  // partner moving on a 4 cm lemniscate round the arm's upright tip.
  const auto doc = nlohmann::json::parse(R"({
    "joints": { "type": "random_interpolated", "seed": 1, "waypoints": 4, "margin": 0.2,
                "max_velocity": 0.8, "max_acceleration": 2.0 },
    "partner": { "type": "lemniscate", "shape": "bernoulli", "centre": [0, 0, 0.457], "size": 0.04,
                 "plane": "xz", "period": 3, "phase": 0 } })");
  const gen::TrajectorySpec spec = gen::parse_trajectory_spec(config::Node(doc, "omx-trajectory"));
  const auto trajectory = gen::sample_trajectory(spec, sampling_context(scene, 1));
  EpisodeRunner runner(scene);
  const EpisodeResult r = runner.run(trajectory, scene_impedance(scene), EpisodeOptions{});
  ASSERT_EQ(r.summary.status, EpisodeStatus::ok) << r.summary.reason;
  EXPECT_EQ(r.summary.steps_completed, scene.timing.steps);
  for (double e : r.summary.tracking_rmse) EXPECT_LT(e, 0.2);
  EXPECT_LE(r.summary.peak_torque, 4.1 + 1e-9);
  EXPECT_GT(r.summary.mean_spring_energy, 0.0);
  EXPECT_NE(r.summary.energy_transferred, 0.0);
}

}  // namespace
}  // namespace imp::physics
