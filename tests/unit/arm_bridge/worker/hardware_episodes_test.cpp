// Episodes on the arm (arm_bridge::HardwareEpisodes behind physics::EpisodeWorker, as
// imp-arm-bridge --worker runs them) against physics::LiveArm: the simulated servos under the
// same bridge logic, in real time at 100 Hz. No DDS, no serial port (the swap test,
// tests/integration/scripts/hardware_swap.sh, runs the emulator on a pty with DDS).
#include "imp/arm_bridge/hardware_episodes.hpp"
#include "imp/arm_bridge/bridge_config.hpp"
#include "imp/common/hash.hpp"
#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/live_arm.hpp"
#include "imp/physics/scene_file.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace imp::arm_bridge {
namespace {

std::string source_file(const std::string& relative) {
  return std::string(IMP_SOURCE_DIR) + "/" + relative;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

BridgeConfig omx_config() {
  BridgeConfig c = load_bridge_config(source_file("services/arm_bridge/bridge/config/openmanipulator-x.json"));
  c.bus_watchdog_s = 0.5;       // a loaded machine must not trip it
  c.activation_ramp_s = 0.2;    // short tests; the rule itself is tested in lifecycle_test
  c.torque_off_after_s = 2.0;
  return c;
}

nlohmann::json arm_scene_json() {
  return nlohmann::json::parse(read_text(source_file("deploy/scenes/openmanipulator-x.json")));
}

/// The real arm's scene with no partner and a short episode (what the hardware can run).
nlohmann::json short_scene_json(std::size_t steps = 40) {
  nlohmann::json s = arm_scene_json();
  s["timing"]["steps"] = steps;
  s["partner"] = {{"type", "none"}};
  return s;
}

physics::Scene scene_of(const nlohmann::json& j) {
  return physics::parse_scene(config::Node(j, "test scene"));
}

const char* kTrajectory = R"({
  "joints": { "type": "random_interpolated", "seed": 3, "waypoints": 3, "margin": 0.3,
              "max_velocity": 0.8, "max_acceleration": 2.0 } })";

const char* kPolicy = R"({
  "policy": { "inputs": [], "hidden": [], "weight_bound": 3,
              "outputs": [ { "param": "kp", "range": [2, 15], "scale": "log" },
                           { "param": "kd", "range": [0.03, 0.15] } ] },
  "objective": "tracking_error" })";

struct Catalogued {
  physics::WorkerCatalog catalog;
  physics::WorkItem item;
};

/// A catalog with one scene, the policy and a trajectory, and an item naming them.
void fill(Catalogued& c, const nlohmann::json& scene_json, std::vector<double> weights) {
  const std::string scene_text = scene_json.dump();
  const std::string scene_hash = content_hash(scene_text);
  ASSERT_EQ(c.catalog.add_scene(scene_hash, scene_text), "");
  const std::string policy_hash = content_hash(kPolicy);
  ASSERT_EQ(c.catalog.add_policy(policy_hash, kPolicy), "");
  const physics::Scene scene = scene_of(scene_json);
  const gen::TrajectorySpec spec =
      gen::parse_trajectory_spec(config::Node(nlohmann::json::parse(kTrajectory), "trajectory"));
  c.catalog.add_trajectory("t1", gen::sample_trajectory(spec, physics::sampling_context(scene, 1)));
  c.item.learner_id = "learner-test";
  c.item.incarnation = 1;
  c.item.scene_hash = scene_hash;
  c.item.policy_hash = policy_hash;
  c.item.trajectory_id = "t1";
  c.item.steps = static_cast<std::uint32_t>(scene.timing.steps);
  c.item.candidate = 7;
  c.item.weights = std::move(weights);
}

/// The bridge on a simulated arm, and the episode worker with the hardware backend.
struct Rig {
  explicit Rig(const physics::Scene& arm_scene, HardwareEpisodeOptions o = {})
      : arm(arm_scene, live_options()), bridge(omx_config(), arm), loop(100.0) {
    EXPECT_EQ(bridge.configure(), "");
    o.idle_hold_s = 0.5;
    episodes = std::make_unique<HardwareEpisodes>(bridge, loop, arm_scene, o, &stop,
                                                  [this](const StateSample& s) {
                                                    samples.push_back(s);
                                                    if (on_cycle) on_cycle(s);
                                                  });
  }
  static physics::LiveArmOptions live_options() {
    physics::LiveArmOptions o;
    o.control_period = 0.01;
    o.physics_dt = 0.001;
    return o;
  }
  physics::EpisodeWorker worker(const physics::WorkerCatalog& catalog) {
    return physics::EpisodeWorker(
        catalog, [this](const physics::EpisodeJob& job) { return episodes->run(job); },
        [this](const physics::Scene& s) { return episodes->check(s); });
  }
  physics::LiveArm arm;
  ArmBridge bridge;
  FixedRateLoop loop;
  std::atomic<bool> stop{false};
  std::vector<StateSample> samples;
  std::function<void(const StateSample&)> on_cycle;
  std::unique_ptr<HardwareEpisodes> episodes;
};

physics::Scene arm_scene() { return physics::load_scene(source_file("deploy/scenes/openmanipulator-x.json")); }

TEST(HardwareScene, TheRealArmWithoutPartnerFitsAndEveryMismatchIsNamed) {
  const physics::Scene arm = arm_scene();
  const BridgeConfig cfg = omx_config();
  EXPECT_EQ(check_scene(scene_of(short_scene_json()), arm, cfg), "");

  // The shipped scene has a partner spring: nothing on the real arm applies its force.
  EXPECT_NE(check_scene(arm, arm, cfg).find("partner 'spring_to_path' cannot be rendered"),
            std::string::npos);
  auto refused = [&](nlohmann::json s, const std::string& expected) {
    const std::string why = check_scene(scene_of(s), arm, cfg);
    EXPECT_NE(why.find(expected), std::string::npos) << "got: " << why;
  };
  nlohmann::json s = short_scene_json();
  s["arms"][0]["links"][1]["length"] = 0.2;
  refused(s, "link forearm is 0.2 m");
  s = short_scene_json();
  s["arms"][0]["links"].erase(2);
  s["arms"][0]["joints"].erase(2);
  refused(s, "2 learner joints, the arm has 3");
  s = short_scene_json();
  s["arms"][0]["joints"][0]["actuation"]["ki"] = 1.0;
  refused(s, "ki must be 0");
  s = short_scene_json();
  s["arms"][0]["joints"][1]["actuation"] = {{"mode", "velocity_motor"}, {"kp", 5}, {"max_impulse", 0.01}};
  refused(s, "joint joint3 is velocity_motor");
  s = short_scene_json();
  s["timing"]["control_period"] = 0.02;
  refused(s, "control period 0.02 s, the bridge runs at 0.01 s");
  s = short_scene_json();
  s["arms"][0]["joints"][0]["initial"] = 1.49;
  refused(s, "joint joint2 starts at 1.49 rad");
}

TEST(HardwareEpisodes, AForeignSceneIsRefusedAsABadRequestWithoutMovingTheArm) {
  Rig rig(arm_scene());
  Catalogued c;
  nlohmann::json s = short_scene_json();
  s["arms"][0]["links"][0]["mass"] = 1.0;
  fill(c, s, std::vector<double>(6, 0.0));
  physics::EpisodeWorker worker = rig.worker(c.catalog);
  const physics::WorkResult r = worker.run(c.item);
  EXPECT_EQ(r.status, physics::WorkStatus::bad_request);
  EXPECT_NE(r.message.find("link upper_arm is 0.13 m, 1 kg"), std::string::npos) << r.message;
  EXPECT_EQ(rig.bridge.lifecycle(), Lifecycle::inactive);  // never activated
  EXPECT_TRUE(rig.samples.empty());
}

TEST(HardwareEpisodes, HomesSlowlyRunsTheEpisodeAndSummarisesItLikeTheSimulator) {
  // The arm starts leaning (away from the start posture), so homing has to move it.
  physics::Scene arm = arm_scene();
  physics::Scene leaning = arm;
  leaning.arms[0].joints[0].initial = 0.4;
  leaning.arms[0].joints[1].initial = -0.3;
  HardwareEpisodeOptions o;
  o.homing_speed = 0.5;
  Rig rig(leaning, o);
  // The scene check compares against the arm's own scene (the same dimensions).
  Catalogued c;
  fill(c, short_scene_json(40), {0.3, 0.1, -0.2, -0.2, 0.0, 0.4});
  physics::EpisodeWorker worker = rig.worker(c.catalog);
  const physics::WorkResult hw = worker.run(c.item);
  ASSERT_EQ(hw.status, physics::WorkStatus::ok) << hw.message;
  EXPECT_EQ(hw.summary.steps_completed, 40u);
  ASSERT_EQ(hw.summary.tracking_rmse.size(), 3u);
  EXPECT_EQ(hw.summary.mean_spring_energy, 0.0);  // no partner
  EXPECT_EQ(hw.summary.energy_transferred, 0.0);
  EXPECT_GT(hw.summary.mean_joint_spring_energy, 0.0);
  EXPECT_GT(hw.summary.peak_torque, 0.0);

  // Homing: 0.4 rad at 0.5 rad/s, and the bridge's target moved no faster than that per cycle
  // (a little more where it catches up with the arm's sag in the one torque-off cycle).
  const auto& t = rig.episodes->last_timing();
  EXPECT_GT(t.homing_s, 0.4 / 0.5 * 0.9);
  std::size_t first_active = 0;
  while (first_active < rig.samples.size() && rig.samples[first_active].lifecycle != Lifecycle::active) {
    ++first_active;
  }
  const std::size_t homing_cycles = static_cast<std::size_t>(0.4 / 0.5 / 0.01);
  ASSERT_GT(rig.samples.size(), first_active + homing_cycles);
  double largest_step = 0.0;
  for (std::size_t i = first_active + 1; i < first_active + homing_cycles; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      largest_step = std::max(largest_step, std::fabs(rig.samples[i].q_target[j] - rig.samples[i - 1].q_target[j]));
    }
  }
  EXPECT_LE(largest_step, 0.5 * 0.01 + 0.002);
  EXPECT_GT(largest_step, 0.5 * 0.01 * 0.5);  // it did move
  // At the start of the episode the arm was at the start posture (the scene's initial angles).
  const std::size_t episode_start = rig.samples.size() - 41;
  for (std::size_t j = 0; j < 3; ++j) EXPECT_NEAR(rig.samples[episode_start].q[j], 0.0, 0.03);

  // The same candidate in the simulator (Bullet, the scene's torque PD): the values agree
  // within what real time and the servo model leave (docs/arm-bridge.md gives the measured gap).
  physics::EpisodeWorker sim(c.catalog);
  const physics::WorkResult s = sim.run(c.item);
  ASSERT_EQ(s.status, physics::WorkStatus::ok) << s.message;
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(hw.summary.tracking_rmse[j], s.summary.tracking_rmse[j],
                0.5 * s.summary.tracking_rmse[j] + 0.005)
        << "joint " << j;
  }
  std::printf("[ measured ] tracking_error value: hardware backend %.6g, simulator %.6g; homing "
              "%.2f s, settling %.2f s, episode %.2f s, %llu overruns\n",
              hw.value, s.value, t.homing_s, t.settle_s, t.episode_s,
              static_cast<unsigned long long>(t.overruns));
}

TEST(HardwareEpisodes, AnEStopDuringTheEpisodeStopsTheArmAndAsksForARetry) {
  Rig rig(arm_scene());
  Catalogued c;
  fill(c, short_scene_json(60), std::vector<double>(6, 0.0));
  int active_cycles = 0;
  rig.on_cycle = [&](const StateSample& s) {
    if (s.lifecycle == Lifecycle::active && ++active_cycles == 30) {
      rig.bridge.estop({"operator", true, "test"});
    }
  };
  physics::EpisodeWorker worker = rig.worker(c.catalog);
  const physics::WorkResult r = worker.run(c.item);
  EXPECT_EQ(r.status, physics::WorkStatus::not_ready);  // the learner sends it again
  EXPECT_NE(r.message.find("estop"), std::string::npos) << r.message;
  EXPECT_EQ(rig.bridge.lifecycle(), Lifecycle::estop);
  ASSERT_FALSE(rig.samples.empty());
  EXPECT_FALSE(rig.samples.back().torque_enabled);
  // While the e-stop is engaged, candidates are answered at once and nothing moves.
  const std::size_t before = rig.samples.size();
  const physics::WorkResult again = worker.run(c.item);
  EXPECT_EQ(again.status, physics::WorkStatus::not_ready);
  EXPECT_EQ(rig.samples.size(), before);
}

TEST(HardwareEpisodes, AfterTheLastEpisodeTheArmIsHeldThenTorqueGoesOff) {
  Rig rig(arm_scene());
  Catalogued c;
  fill(c, short_scene_json(20), std::vector<double>(6, 0.0));
  physics::EpisodeWorker worker = rig.worker(c.catalog);
  ASSERT_EQ(worker.run(c.item).status, physics::WorkStatus::ok);
  const double end_q = rig.bridge.state().q[0];
  for (int k = 0; k < 30; ++k) rig.episodes->idle_cycle();  // 0.3 s < idle_hold_s 0.5
  EXPECT_EQ(rig.bridge.lifecycle(), Lifecycle::active);
  EXPECT_NEAR(rig.bridge.state().q[0], end_q, 0.02);  // held, not fallen
  for (int k = 0; k < 40; ++k) rig.episodes->idle_cycle();
  EXPECT_EQ(rig.bridge.lifecycle(), Lifecycle::inactive);
  EXPECT_FALSE(rig.bridge.state().torque_enabled);
}

}  // namespace
}  // namespace imp::arm_bridge
