// The episode runner on the shipped scenes: tracking, determinism, statuses, callbacks.
#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/scene_file.hpp"
#include "imp_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>

namespace imp::physics {
namespace {

struct Config {
  Scene scene;
  gen::SampledTrajectory trajectory;
};

Config load_config(int n, std::optional<std::uint64_t> seed = std::nullopt) {
  const std::string c = "paper-config" + std::to_string(n) + ".json";
  Config cfg;
  cfg.scene = load_scene(test::source_path("deploy/scenes/" + c));
  const auto spec = gen::load_trajectory_spec(test::source_path("deploy/trajectories/" + c));
  cfg.trajectory = gen::sample_trajectory(spec, sampling_context(cfg.scene, seed));
  return cfg;
}

// Bitwise equality of everything the runner produced (via the exact CSV and the summary).
std::string fingerprint(const EpisodeResult& r) {
  std::ostringstream out;
  write_record_csv(out, r.record);
  out << summary_to_json(r.summary).dump();
  return out.str();
}

TEST(Episode, AllShippedConfigurationsRunStably) {
  for (int n = 1; n <= 3; ++n) {
    SCOPED_TRACE(n);
    Config cfg = load_config(n);
    EpisodeRunner runner(cfg.scene);
    const EpisodeResult r = runner.run(cfg.trajectory, scene_impedance(cfg.scene));
    ASSERT_EQ(r.summary.status, EpisodeStatus::ok) << r.summary.reason;
    EXPECT_EQ(r.summary.steps_completed, 360u);
    EXPECT_EQ(r.record.steps.size(), 360u);
    // Measured here: tracking RMSE below 0.03 rad on every joint with the default gains.
    for (double e : r.summary.tracking_rmse) EXPECT_LT(e, 0.05);
    EXPECT_EQ(r.summary.limit_hits, 0u);
    // No servo chatter: a discrete loop that oscillates at the physics rate shows joint
    // velocities that the motion between control steps does not (gains with
    // dt * eig(M^-1 Kd) > 2 did exactly that at 1-2 rad/s while q looked fine).
    double worst = 0.0;
    for (std::size_t k = 1; k < r.record.steps.size(); ++k) {
      const auto& a = r.record.steps[k - 1];
      const auto& b = r.record.steps[k];
      for (std::size_t j = 0; j < b.q.size(); ++j) {
        const double mean_rate = (b.q[j] - a.q[j]) / cfg.scene.timing.control_period;
        worst = std::max(worst, std::fabs(0.5 * (a.qd[j] + b.qd[j]) - mean_rate));
      }
    }
    EXPECT_LT(worst, 0.05) << "rad/s";
  }
}

TEST(Episode, IsBitIdenticalWhateverRanBefore) {
  Config cfg = load_config(1);
  const Impedance base = scene_impedance(cfg.scene);
  Impedance soft = base;
  for (auto& j : soft.joints) j.kp *= 0.1;

  EpisodeRunner runner(cfg.scene);
  const std::string first = fingerprint(runner.run(cfg.trajectory, base));
  runner.run(cfg.trajectory, soft);  // a different episode in between
  const std::string again = fingerprint(runner.run(cfg.trajectory, base));
  EpisodeRunner fresh(cfg.scene);
  const std::string other_runner = fingerprint(fresh.run(cfg.trajectory, base));
  EXPECT_EQ(first, again);
  EXPECT_EQ(first, other_runner);
  EXPECT_NE(first, fingerprint(runner.run(cfg.trajectory, soft)));
}

// A worker stops a speculation found moot while it runs (EpisodeOptions::keep_going): the
// episode ends there, marked stopped, and the next one on the same runner is bit-identical to
// a fresh runner's, in both configurations (2: velocity motors and their limits).
TEST(Episode, AnEpisodeStoppedEarlyLeavesTheNextOneUntouched) {
  for (int c : {1, 2}) {
    Config cfg = load_config(c);
    const Impedance base = scene_impedance(cfg.scene);
    Impedance soft = base;
    for (auto& j : soft.joints) j.kp *= 0.1;
    EpisodeRunner runner(cfg.scene);
    EpisodeOptions stop;
    int asked = 0;
    stop.keep_going = [&] { return ++asked < 3; };
    const EpisodeResult stopped = runner.run(cfg.trajectory, soft, stop);
    EXPECT_TRUE(stopped.stopped);
    EXPECT_EQ(asked, 3);
    EXPECT_EQ(stopped.summary.steps_completed, 96u) << "asked at steps 32, 64, 96";
    EXPECT_NE(stopped.summary.reason.find("stopped at step 96"), std::string::npos);
    const std::string after = fingerprint(runner.run(cfg.trajectory, base));
    EpisodeRunner fresh(cfg.scene);
    EXPECT_EQ(after, fingerprint(fresh.run(cfg.trajectory, base))) << "configuration " << c;
    EpisodeOptions go_on;
    go_on.keep_going = [] { return true; };
    const EpisodeResult full = fresh.run(cfg.trajectory, base, go_on);
    EXPECT_FALSE(full.stopped);
    EXPECT_EQ(fingerprint(full), after) << "asking alone changes nothing";
  }
}

// The defect: configuration 2 (velocity motors, limit hits) counted limit_hits from a stale
// solver impulse, so the count depended on the episodes run before in the same process: the
// sixth evaluation of `imp learn config2-impulse` (these gains, in this order) showed 343
// hits, `imp episode` with its gains 269.
TEST(Episode, LimitHitsDoNotDependOnTheEpisodesBefore) {
  Config cfg = load_config(2);
  const double sequence[][3] = {{4.4160821351976312, 0.31368624576601589, 0.93294351668232989},
                                {7.7477857822198084, 0.31368624576601589, 0.93294351668232989},
                                {7.8553837453814683, 0.31368624576601589, 0.93294351668232989},
                                {7.8553837453814683, 6.0665368889170557, 0.93294351668232989},
                                {7.8553837453814683, 0.0077738326573660813, 0.93294351668232989},
                                {7.8553837453814683, 0.0051178497777766363, 0.93294351668232989}};
  auto impedance = [&](const double* impulses) {
    Impedance imp = scene_impedance(cfg.scene);
    for (std::size_t j = 0; j < imp.joints.size() && j < 3; ++j) imp.joints[j].max_impulse = impulses[j];
    return imp;
  };
  EpisodeRunner runner(cfg.scene);
  EpisodeSummary last;
  for (const auto& gains : sequence) last = runner.run(cfg.trajectory, impedance(gains)).summary;
  EpisodeRunner fresh(cfg.scene);
  const EpisodeSummary alone = fresh.run(cfg.trajectory, impedance(sequence[5])).summary;
  EXPECT_GT(alone.limit_hits, 0u) << "the case must hit its limits to test anything";
  EXPECT_EQ(last.limit_hits, alone.limit_hits);
  EXPECT_EQ(last.energy_transferred, alone.energy_transferred);
}

TEST(Episode, PidTracksASlowTarget) {
  Scene scene = default_scene();
  gen::TrajectorySpec spec;
  gen::RandomTrajectorySpec slow;
  slow.max_velocity = 0.2;
  slow.max_acceleration = 0.5;
  spec.joints.kind = slow;
  EpisodeRunner runner(scene);
  const auto traj = gen::sample_trajectory(spec, sampling_context(scene));
  const EpisodeResult r = runner.run(traj, scene_impedance(scene));
  ASSERT_EQ(r.summary.status, EpisodeStatus::ok);
  // Measured here: below 4e-3 rad on every joint.
  for (double e : r.summary.tracking_rmse) EXPECT_LT(e, 0.01);
}

TEST(Episode, SpringEnergyIsHalfKTimesElongationSquared) {
  Config cfg = load_config(1);
  EpisodeRunner runner(cfg.scene);
  const EpisodeResult r = runner.run(cfg.trajectory, scene_impedance(cfg.scene));
  const double k = cfg.scene.partner.stiffness;
  double mean = 0.0;
  for (const StepRecord& row : r.record.steps) {
    EXPECT_NEAR(row.spring_energy, 0.5 * k * row.spring_elongation * row.spring_elongation, 1e-9);
    mean += row.spring_energy;
  }
  EXPECT_NEAR(r.summary.mean_spring_energy, mean / 360.0, 1e-9);
  EXPECT_GT(r.summary.mean_spring_energy, 0.0);
  EXPECT_DOUBLE_EQ(r.summary.energy_transferred, r.record.steps.back().energy_transferred);
}

TEST(Episode, SofterJointsStoreMoreEnergyInTheirVirtualSprings) {
  // Lower kp: larger errors; 0.5 kp e^2 grows as the error grows faster than kp falls.
  Config cfg = load_config(1);
  EpisodeRunner runner(cfg.scene);
  Impedance stiff = scene_impedance(cfg.scene);
  Impedance soft = stiff;
  for (auto& j : soft.joints) {
    j.kp *= 0.05;
    j.ki *= 0.05;
  }
  const auto a = runner.run(cfg.trajectory, stiff).summary;
  const auto b = runner.run(cfg.trajectory, soft).summary;
  ASSERT_EQ(b.status, EpisodeStatus::ok);
  EXPECT_GT(b.tracking_rmse[0], a.tracking_rmse[0]);
  EXPECT_GT(b.mean_joint_spring_energy, a.mean_joint_spring_energy);
}

TEST(Episode, MismatchedInputsAreReportedNotSimulated) {
  Config cfg = load_config(1);
  EpisodeRunner runner(cfg.scene);
  Impedance wrong_size = scene_impedance(cfg.scene);
  wrong_size.joints.pop_back();
  auto r = runner.run(cfg.trajectory, wrong_size);
  EXPECT_EQ(r.summary.status, EpisodeStatus::invalid_input);
  EXPECT_NE(r.summary.reason.find("impedance has 2 joints"), std::string::npos);

  Impedance nan = scene_impedance(cfg.scene);
  nan.joints[1].kd = std::nan("");
  r = runner.run(cfg.trajectory, nan);
  EXPECT_EQ(r.summary.status, EpisodeStatus::invalid_input);
  EXPECT_NE(r.summary.reason.find("kd of joint 1"), std::string::npos);

  gen::SampledTrajectory no_partner = cfg.trajectory;
  no_partner.partner = gen::PartnerKind::none;
  r = runner.run(no_partner, scene_impedance(cfg.scene));
  EXPECT_EQ(r.summary.status, EpisodeStatus::invalid_input);
  EXPECT_NE(r.summary.reason.find("needs a trajectory with a partner path"), std::string::npos);
  EXPECT_EQ(r.summary.steps_completed, 0u);
}

TEST(Episode, ADivergingStateEndsWithAStatusAndReason) {
  // A derivative gain far past the discrete stability bound (kd dt / I >> 2) on the distal
  // joint, with no torque limit to save it.
  Config cfg = load_config(1);
  cfg.scene.arms[0].joints[2].actuation.torque_limit = 1e9;
  EpisodeRunner runner(cfg.scene);
  Impedance imp = scene_impedance(cfg.scene);
  imp.joints[2].kd = 1e6;
  const EpisodeResult r = runner.run(cfg.trajectory, imp);
  EXPECT_EQ(r.summary.status, EpisodeStatus::diverged);
  EXPECT_NE(r.summary.reason.find("arm.J"), std::string::npos) << r.summary.reason;
  EXPECT_LT(r.summary.steps_completed, 360u);
}

TEST(Episode, CallbackCanChangeTheImpedanceDuringTheEpisode) {
  Config cfg = load_config(1);
  EpisodeRunner runner(cfg.scene);
  const Impedance imp = scene_impedance(cfg.scene);
  const auto plain = runner.run(cfg.trajectory, imp);

  std::size_t calls = 0;
  EpisodeOptions options;
  options.on_step = [&](const StepObservation& obs, Impedance& current) {
    EXPECT_EQ(obs.step, calls);
    EXPECT_EQ(obs.q->size(), 3u);
    ++calls;
    if (obs.step == 180) {
      for (auto& j : current.joints) j.kp *= 0.1;
    }
  };
  const auto changed = runner.run(cfg.trajectory, imp, options);
  EXPECT_EQ(calls, 360u);
  ASSERT_EQ(changed.summary.status, EpisodeStatus::ok);
  // Identical until the change, different after it.
  EXPECT_EQ(plain.record.steps[179].q, changed.record.steps[179].q);
  EXPECT_NE(plain.record.steps[359].q, changed.record.steps[359].q);

  options.on_step = [](const StepObservation& obs, Impedance& current) {
    if (obs.step == 10) current.joints[0].kp = -1.0;
  };
  const auto bad = runner.run(cfg.trajectory, imp, options);
  EXPECT_EQ(bad.summary.status, EpisodeStatus::invalid_input);
  EXPECT_NE(bad.summary.reason.find("step 10"), std::string::npos);
}

TEST(Episode, VelocityMotorHoldsThePostureWithinItsImpulse) {
  // Configuration 2: the motors hold the posture against the force while max_impulse allows;
  // a much smaller max impulse lets the force move the arm (larger error).
  Config cfg = load_config(2);
  EpisodeRunner runner(cfg.scene);
  Impedance strong = scene_impedance(cfg.scene);
  Impedance weak = strong;
  for (auto& j : weak.joints) j.max_impulse *= 0.05;
  const auto a = runner.run(cfg.trajectory, strong).summary;
  const auto b = runner.run(cfg.trajectory, weak).summary;
  ASSERT_EQ(a.status, EpisodeStatus::ok) << a.reason;
  ASSERT_EQ(b.status, EpisodeStatus::ok) << b.reason;
  EXPECT_LT(a.tracking_rmse[0], 0.01);
  EXPECT_GT(b.tracking_rmse[0], 10 * a.tracking_rmse[0] + 1e-3);
  // The motor's torque never exceeds max_impulse / dt.
  EXPECT_LE(b.peak_torque, weak.joints[0].max_impulse / cfg.scene.timing.physics_dt() * 1.000001);
}

SpringModulation steps_modulation(std::vector<DrawnTime> times, std::vector<double> stiffness,
                                   std::vector<double> damping, std::uint64_t seed = 1) {
  SpringModulation m;
  m.kind = SpringModulationKind::steps;
  m.times = std::move(times);
  m.stiffness_factors = std::move(stiffness);
  m.damping_factors = std::move(damping);
  m.seed = seed;
  return m;
}

TEST(SpringSchedule, StepsHoldEachFactorFromItsTimeOn) {
  const SpringSchedule s(steps_modulation({{2, 2}, {4, 4}}, {3, 0.5}, {0.25, 2}));
  EXPECT_EQ(s.at(0).stiffness, 1);
  EXPECT_EQ(s.at(1.999).stiffness, 1);
  EXPECT_EQ(s.at(1.999).damping, 1);
  EXPECT_EQ(s.at(2).stiffness, 3);  // right-continuous: the new factor at the step's time
  EXPECT_EQ(s.at(2).damping, 0.25);
  EXPECT_EQ(s.at(3.9).stiffness, 3);
  EXPECT_EQ(s.at(4).stiffness, 0.5);
  EXPECT_EQ(s.at(4).damping, 2);
  EXPECT_EQ(s.at(1e5).stiffness, 0.5);
  // Damping factors not given: the damping stays.
  const SpringSchedule k_only(steps_modulation({{2, 2}}, {3}, {}));
  EXPECT_EQ(k_only.at(5).stiffness, 3);
  EXPECT_EQ(k_only.at(5).damping, 1);
  EXPECT_TRUE(SpringSchedule(SpringModulation{}).constant());
  EXPECT_FALSE(s.constant());
}

TEST(SpringSchedule, RampGoesFromOneToTheEndFactorThenHolds) {
  SpringModulation m;
  m.kind = SpringModulationKind::ramp;
  m.start_time = {1, 1};
  m.duration = {2, 2};
  m.stiffness_factor = 3;
  m.damping_factor = 0.5;
  const SpringSchedule linear(m);
  EXPECT_EQ(linear.at(0.5).stiffness, 1);
  EXPECT_EQ(linear.at(1).stiffness, 1);
  EXPECT_DOUBLE_EQ(linear.at(1.5).stiffness, 1.5);
  EXPECT_DOUBLE_EQ(linear.at(2).stiffness, 2);
  EXPECT_DOUBLE_EQ(linear.at(2).damping, 0.75);
  EXPECT_EQ(linear.at(3).stiffness, 3);
  EXPECT_EQ(linear.at(50).damping, 0.5);
  m.cosine = true;
  const SpringSchedule cosine(m);
  EXPECT_DOUBLE_EQ(cosine.at(1.5).stiffness, 1 + 2 * 0.5 * (1 - std::cos(M_PI / 4)));
  EXPECT_DOUBLE_EQ(cosine.at(2).stiffness, 2);  // half way either shape
  EXPECT_EQ(cosine.at(3).stiffness, 3);
}

TEST(SpringSchedule, RangesAreDrawnFromTheSeedAndOnlyFromIt) {
  auto times = [](std::vector<DrawnTime> t, std::uint64_t seed) {
    return SpringSchedule(steps_modulation(t, std::vector<double>(t.size(), 2.0), {}, seed))
        .change_times();
  };
  const auto a = times({{1, 2}, {3, 4}}, 5);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_GE(a[0], 1);
  EXPECT_LT(a[0], 2);
  EXPECT_GE(a[1], 3);
  EXPECT_LT(a[1], 4);
  EXPECT_EQ(a, times({{1, 2}, {3, 4}}, 5));  // the same seed: the same times
  EXPECT_NE(a, times({{1, 2}, {3, 4}}, 6));
  // A fixed time consumes its draw: the second time does not depend on the first being fixed.
  EXPECT_EQ(times({{1.5, 1.5}, {3, 4}}, 5)[1], a[1]);
  EXPECT_THROW(times({{1, 3}, {2, 4}}, 5), std::invalid_argument);  // could be out of order
  EXPECT_THROW(SpringSchedule(steps_modulation({{1, 1}}, {-1}, {})), std::invalid_argument);
}

// match-1dof: a one-link arm (L 1 m, pivot 1 m up, q tips it towards +x) and a spring
// (k 10 N/m, c 2 N s/m, rest length 0) to a body on a Gerono path.
struct OneLink {
  Scene scene = load_scene(test::source_path("deploy/scenes/match-1dof.json"));
  gen::SampledTrajectory trajectory = gen::sample_trajectory(
      gen::load_trajectory_spec(test::source_path("deploy/trajectories/match-1dof.json")),
      sampling_context(scene));
};

TEST(SpringModulation, TheSpringForceFollowsTheScheduledStiffnessAndDamping) {
  OneLink plain;
  OneLink modulated;
  modulated.scene.partner.modulation = steps_modulation({{2, 2}, {4, 4}}, {3, 0.5}, {0.25, 2});
  const SpringSchedule schedule(modulated.scene.partner.modulation);
  ASSERT_EQ(plain.scene.partner.rest_length, 0.0);
  const double k = plain.scene.partner.stiffness, c = plain.scene.partner.damping;
  const Impedance imp = scene_impedance(plain.scene);
  const EpisodeResult a = EpisodeRunner(plain.scene).run(plain.trajectory, imp);
  const EpisodeResult b = EpisodeRunner(modulated.scene).run(modulated.trajectory, imp);
  ASSERT_EQ(b.summary.status, EpisodeStatus::ok) << b.summary.reason;
  ASSERT_EQ(b.record.steps.size(), 360u);
  std::size_t checked[3] = {0, 0, 0};  // rows in each phase of the schedule
  for (std::size_t row = 0; row < b.record.steps.size(); ++row) {
    const StepRecord& r = b.record.steps[row];
    // The force at the end of control step `row`: the spring and damper, at the schedule's
    // values for that time, between the end effector and the path's sample row + 1.
    const double q = r.q[0], qd = r.qd[0];
    const Eigen::Vector3d x{std::sin(q), 0.0, 1.0 + std::cos(q)};
    const Eigen::Vector3d v{std::cos(q) * qd, 0.0, -std::sin(q) * qd};
    const SpringSchedule::Factors f = schedule.at(r.time);
    const Eigen::Vector3d expected = k * f.stiffness * (plain.trajectory.partner_position[row + 1] - x) +
                                     c * f.damping * (plain.trajectory.partner_velocity[row + 1] - v);
    ASSERT_LT((r.interaction_force - expected).norm(), 1e-9) << "row " << row << " t " << r.time;
    EXPECT_NEAR(r.spring_energy, 0.5 * k * f.stiffness * r.spring_elongation * r.spring_elongation,
                1e-12);
    checked[r.time < 2 ? 0 : r.time < 4 ? 1 : 2] += 1;
  }
  EXPECT_GT(checked[0], 100u);
  EXPECT_GT(checked[1], 100u);
  EXPECT_GT(checked[2], 100u);
  // The same episode as the unmodulated one, bit for bit, until the first change; not after.
  for (std::size_t row = 0; row + 2 < 120; ++row) {
    ASSERT_EQ(a.record.steps[row].q, b.record.steps[row].q) << row;
    ASSERT_EQ(a.record.steps[row].interaction_force, b.record.steps[row].interaction_force) << row;
  }
  EXPECT_NE(a.record.steps[130].interaction_force, b.record.steps[130].interaction_force);
  EXPECT_NE(a.summary.energy_transferred, b.summary.energy_transferred);
}

TEST(SpringModulation, EpisodesAreBitIdenticalAndTheSeedMovesTheChange) {
  OneLink cfg;
  cfg.scene.partner.modulation = steps_modulation({{1, 5}}, {4}, {}, 3);
  const Impedance imp = scene_impedance(cfg.scene);
  EpisodeRunner runner(cfg.scene);
  const std::string first = fingerprint(runner.run(cfg.trajectory, imp));
  EXPECT_EQ(first, fingerprint(runner.run(cfg.trajectory, imp)));
  EXPECT_EQ(first, fingerprint(EpisodeRunner(cfg.scene).run(cfg.trajectory, imp)));
  Scene other = cfg.scene;
  other.partner.modulation.seed = 4;
  EXPECT_NE(SpringSchedule(other.partner.modulation).change_times(),
            SpringSchedule(cfg.scene.partner.modulation).change_times());
  EXPECT_NE(first, fingerprint(EpisodeRunner(other).run(cfg.trajectory, imp)));
}

}  // namespace
}  // namespace imp::physics
