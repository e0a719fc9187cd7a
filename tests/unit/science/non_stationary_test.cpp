// Non-stationary partners and online learning (docs/non-stationary.md): the chirp partner's
// path has the frequencies its spec gives, the causal frequency estimate follows it on the
// real episode, and online learning moves a stationary match-1dof arm toward its known optimum.

#include "imp/generator/trajectory_spec.hpp"
#include "imp/learner/online_learning.hpp"
#include "imp/learner/seed_set.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/scene_file.hpp"
#include "imp/policy/oscillation_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace imp::learn {
namespace {

const std::string kDeploy = std::string(IMP_SOURCE_DIR) + "/deploy/";

/// Times where the sampled partner's x coordinate crosses the centre (linear interpolation).
std::vector<double> centre_crossings(const gen::SampledTrajectory& t, double centre_x) {
  std::vector<double> out;
  for (std::size_t k = 1; k < t.partner_position.size(); ++k) {
    const double a = t.partner_position[k - 1].x() - centre_x;
    const double b = t.partner_position[k].x() - centre_x;
    if ((a < 0.0) != (b < 0.0)) out.push_back((static_cast<double>(k - 1) + a / (a - b)) * t.control_period);
  }
  return out;
}

TEST(NonStationary, ChirpPathHasTheSpecsFrequenciesBeforeAndAfterTheSweep) {
  const physics::Scene scene = physics::load_scene(kDeploy + "scenes/nonstationary-1dof.json");
  const gen::TrajectorySpec spec =
      gen::load_trajectory_spec(kDeploy + "trajectories/nonstationary-chirp.json");
  const auto& lem = std::get<gen::LemniscateSpec>(spec.partner.kind);
  for (std::uint64_t seed : {3u, 4u}) {
    gen::SamplingContext context = physics::sampling_context(scene);
    context.seed_override = seed;
    const gen::SampledTrajectory t = gen::sample_trajectory(spec, context);
    gen::LemniscateSpec seeded = lem;
    seeded.modulation.seed = seed;
    const gen::FrequencySchedule schedule(lem.period, seeded.modulation);
    const double start = schedule.knots()[1].time;
    const double end = schedule.knots().back().time;
    ASSERT_GE(start, 1.0);  // the spec's ranges: start in [1, 5], duration in [3, 6]
    ASSERT_LT(start, 5.0);
    ASSERT_GE(end - start, 3.0);
    ASSERT_LT(end - start, 6.0);
    const std::vector<double> c = centre_crossings(t, lem.centre.x());
    int before = 0, after = 0;
    for (std::size_t i = 1; i < c.size(); ++i) {
      const double half_period = c[i] - c[i - 1];
      if (c[i] < start) {
        EXPECT_NEAR(half_period, 0.5, 1e-3) << "seed " << seed;  // 1 Hz
        ++before;
      } else if (c[i - 1] > end) {
        EXPECT_NEAR(half_period, 0.25, 1e-3) << "seed " << seed;  // 2 Hz
        ++after;
      }
    }
    EXPECT_GE(before, 1);
    EXPECT_GE(after, 4);
  }
}

TEST(NonStationary, FrequencyEstimateFollowsTheChirpOnTheRealEpisode) {
  const physics::Scene scene = physics::load_scene(kDeploy + "scenes/nonstationary-1dof.json");
  const gen::TrajectorySpec spec =
      gen::load_trajectory_spec(kDeploy + "trajectories/nonstationary-chirp.json");
  gen::SamplingContext context = physics::sampling_context(scene);
  context.seed_override = 5;
  const gen::SampledTrajectory t = gen::sample_trajectory(spec, context);
  gen::LemniscateSpec lem = std::get<gen::LemniscateSpec>(spec.partner.kind);
  lem.modulation.seed = 5;
  const gen::FrequencySchedule schedule(lem.period, lem.modulation);
  const double end = schedule.knots().back().time;

  policy::OscillationEstimator estimator;
  double worst_settled = 0.0;
  int checked = 0;
  physics::EpisodeOptions options;
  options.record = false;
  options.on_step = [&](const physics::StepObservation& obs, physics::Impedance&) {
    estimator.observe(obs.time, obs.interaction_force, *obs.qd);
    // One period after the sweep ends the estimate has only the new frequency's crossings.
    if (obs.time > end + 0.75) {
      worst_settled = std::max(worst_settled, std::fabs(estimator.frequency() - 2.0) / 2.0);
      ++checked;
    }
  };
  physics::EpisodeRunner runner(scene);
  const auto r = runner.run(t, physics::scene_impedance(scene), options);
  ASSERT_EQ(r.summary.status, physics::EpisodeStatus::ok) << r.summary.reason;
  ASSERT_GT(checked, 30);
  EXPECT_LT(worst_settled, 0.03);
}

ExperimentSpec match_1dof() { return load_experiment(kDeploy + "experiments/match-1dof.json"); }

/// The policy weights for (kp, kd) on match-1dof's log ranges [2, 200] and [0.2, 20]
/// (the output is (tanh(w) + 1) / 2 of the log-range fraction).
std::vector<double> weights_for(double kp, double kd) {
  auto w = [](double v, double lo) { return std::atanh(2.0 * std::log(v / lo) / std::log(100.0) - 1.0); };
  return {w(kp, 2.0), w(kd, 0.2)};
}

TEST(OnlineLearning, MovesTheStationaryMatchTowardItsKnownOptimum) {
  // Start far from the match (kp* 19.68, kd* 2: docs/impedance-matching.md): kp 5, kd 0.5.
  OnlineSettings s;
  s.duration_s = 200.0;
  s.window_s = 1.0;
  s.settle_s = 1.0 / 3.0;  // the scored 2/3 s is one period of the 1.5 Hz partner
  const OnlineResult r = run_online(match_1dof(), weights_for(5.0, 0.5), s);
  ASSERT_EQ(r.summary.status, physics::EpisodeStatus::ok) << r.summary.reason;
  ASSERT_EQ(r.windows.size(), 200u);
  ExperimentSetup setup(match_1dof());
  const physics::Impedance start = setup.policy().impedance(weights_for(5.0, 0.5), setup.base_impedance());
  EXPECT_NEAR(start.joints[0].kp, 5.0, 1e-9);
  const physics::Impedance end = setup.policy().impedance(r.final_weights, setup.base_impedance());
  EXPECT_NEAR(end.joints[0].kp, 19.68, 0.25 * 19.68);
  EXPECT_NEAR(end.joints[0].kd, 2.0, 0.25 * 2.0);
  // The power taken in the last 50 windows against the start gains held for the whole run.
  ExperimentSpec held = match_1dof();
  held.scene["timing"]["steps"] = 12000;
  ExperimentSetup held_setup(held);
  const double start_power = held_setup.evaluate(weights_for(5.0, 0.5)).value / 200.0;
  double last = 0.0;
  for (std::size_t i = 150; i < 200; ++i) last += r.windows[i].mean_power / 50.0;
  EXPECT_GT(last, 1.8 * start_power);
  EXPECT_GT(last, 0.95 * 0.0711);  // P* of the continuous model
}

TEST(OnlineLearning, SameSettingsGiveTheSameRunBitForBit) {
  OnlineSettings s;
  s.duration_s = 20.0;
  const OnlineResult a = run_online(match_1dof(), weights_for(5.0, 0.5), s);
  const OnlineResult b = run_online(match_1dof(), weights_for(5.0, 0.5), s);
  ASSERT_EQ(a.windows.size(), b.windows.size());
  for (std::size_t i = 0; i < a.windows.size(); ++i) {
    EXPECT_EQ(a.windows[i].weights, b.windows[i].weights);
    EXPECT_EQ(a.windows[i].mean_power, b.windows[i].mean_power);
  }
  s.seed = 2;
  const OnlineResult c = run_online(match_1dof(), weights_for(5.0, 0.5), s);
  EXPECT_NE(a.final_weights, c.final_weights);
}

TEST(OnlineLearning, RejectsSettingsOutOfRange) {
  OnlineSettings s;
  s.settle_s = s.window_s;
  EXPECT_THROW(run_online(match_1dof(), weights_for(5.0, 0.5), s), std::invalid_argument);
  EXPECT_THROW(run_online(match_1dof(), {0.0}, OnlineSettings{}), std::invalid_argument);
}

TEST(SeedSet, ReplacesTheModulationSeedAndKeepsTheRest) {
  const ExperimentSpec spec = load_experiment(kDeploy + "experiments/nonstationary-chirp-constant.json");
  const ExperimentSpec seeded = with_trajectory_seed(spec, 42);
  EXPECT_EQ(seeded.trajectory["partner"]["modulation"]["seed"], 42);
  nlohmann::json rest = seeded.trajectory;
  rest["partner"]["modulation"]["seed"] = spec.trajectory["partner"]["modulation"]["seed"];
  EXPECT_EQ(rest, spec.trajectory);
  SeedSet set(spec, {1, 2});
  const std::vector<double> v = set.values({0.0, 0.0});
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NE(v[0], v[1]);  // different chirps, different energies
  EXPECT_DOUBLE_EQ(set.mean({0.0, 0.0}), 0.5 * (v[0] + v[1]));
}

}  // namespace
}  // namespace imp::learn
