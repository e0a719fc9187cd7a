// Trajectory specs: parsing (values, defaults, errors with their JSON path) and sampling.

#include "imp/generator/trajectory_spec.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

namespace imp::gen {
namespace {

using nlohmann::json;

TrajectorySpec parse(const json& j) { return parse_trajectory_spec(config::Node(j, "test.json")); }

/// The message of the ConfigError that parsing `j` throws ("" if none).
std::string parse_error(const json& j) {
  try {
    parse(j);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_PARSE_ERROR(j, fragment)                                                    \
  do {                                                                                     \
    const std::string message = parse_error(j);                                            \
    EXPECT_NE(message.find(fragment), std::string::npos)                                   \
        << "expected an error containing '" << (fragment) << "', got '" << message << "'"; \
  } while (0)

SamplingContext make_context() {
  SamplingContext c;
  c.control_period = 1.0 / 60.0;
  c.steps = 360;
  c.start = {0.0, 0.5, -0.3};
  c.lower = {-1.5, -1.0, -2.0};
  c.upper = {1.5, 2.0, 1.0};
  return c;
}

TEST(TrajectorySpec, ParsesAFullConfiguration1Spec) {
  const json j = json::parse(R"({
    "joints":  { "type": "random_interpolated", "seed": 7, "waypoints": 9, "margin": 0.1,
                 "max_velocity": 1.5, "max_acceleration": 3.0 },
    "partner": { "type": "lemniscate", "shape": "gerono", "centre": [0.1, 0.2, 0.3],
                 "size": 2.0, "plane": "yz", "period": 5.0, "phase": 0.25 } })");
  const TrajectorySpec spec = parse(j);
  const auto* r = std::get_if<RandomTrajectorySpec>(&spec.joints.kind);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->seed, 7u);
  EXPECT_EQ(r->waypoints, 9u);
  EXPECT_EQ(r->margin, 0.1);
  EXPECT_EQ(r->max_velocity, 1.5);
  EXPECT_EQ(r->max_acceleration, 3.0);
  const auto* l = std::get_if<LemniscateSpec>(&spec.partner.kind);
  ASSERT_NE(l, nullptr);
  EXPECT_EQ(l->shape, LemniscateShape::gerono);
  EXPECT_EQ(l->centre, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(l->size, 2.0);
  EXPECT_EQ(l->axis_u, Eigen::Vector3d::UnitY());
  EXPECT_EQ(l->axis_v, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(l->period, 5.0);
  EXPECT_EQ(l->phase, 0.25);
}

TEST(TrajectorySpec, ParsesAFullConfiguration2Spec) {
  const json j = json::parse(R"({
    "joints":  { "type": "hold" },
    "partner": { "type": "force", "signal": "chirp", "amplitude": 4.0, "direction": [0, 0, -2],
                 "start_time": 1.0, "frequency": 0.2, "end_frequency": 3.0, "duration": 5.0 } })");
  const TrajectorySpec spec = parse(j);
  EXPECT_TRUE(std::holds_alternative<HoldSpec>(spec.joints.kind));
  const auto* f = std::get_if<ForceSignalSpec>(&spec.partner.kind);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->kind, ForceSignalKind::chirp);
  EXPECT_EQ(f->amplitude, 4.0);
  EXPECT_EQ(f->direction, Eigen::Vector3d(0.0, 0.0, -1.0));
  EXPECT_EQ(f->start_time, 1.0);
  EXPECT_EQ(f->frequency, 0.2);
  EXPECT_EQ(f->end_frequency, 3.0);
  EXPECT_EQ(f->duration, 5.0);

  const TrajectorySpec prbs = parse(
      json::parse(R"({"partner": {"type": "force", "signal": "prbs", "dwell": 0.5, "seed": 99}})"));
  const auto* p = std::get_if<ForceSignalSpec>(&prbs.partner.kind);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->kind, ForceSignalKind::prbs);
  EXPECT_EQ(p->dwell, 0.5);
  EXPECT_EQ(p->seed, 99u);

  const TrajectorySpec multi = parse(
      json::parse(R"({"partner": {"type": "force", "signal": "multisine", "components": 12}})"));
  EXPECT_EQ(std::get<ForceSignalSpec>(multi.partner.kind).components, 12u);
}

TEST(TrajectorySpec, MissingKeysTakeTheStructDefaults) {
  const TrajectorySpec empty = parse(json::object());
  EXPECT_TRUE(std::holds_alternative<HoldSpec>(empty.joints.kind));
  EXPECT_TRUE(std::holds_alternative<NoPartnerSpec>(empty.partner.kind));

  const TrajectorySpec spec = parse(json::parse(
      R"({"joints": {"type": "random_interpolated"}, "partner": {"type": "lemniscate"}})"));
  const RandomTrajectorySpec rd;
  const auto& r = std::get<RandomTrajectorySpec>(spec.joints.kind);
  EXPECT_EQ(r.seed, rd.seed);
  EXPECT_EQ(r.waypoints, rd.waypoints);
  EXPECT_EQ(r.margin, rd.margin);
  EXPECT_EQ(r.max_velocity, rd.max_velocity);
  EXPECT_EQ(r.max_acceleration, rd.max_acceleration);
  const LemniscateSpec ld;
  const auto& l = std::get<LemniscateSpec>(spec.partner.kind);
  EXPECT_EQ(l.shape, ld.shape);
  EXPECT_EQ(l.size, ld.size);
  EXPECT_EQ(l.axis_u, ld.axis_u);
  EXPECT_EQ(l.axis_v, ld.axis_v);
  EXPECT_EQ(l.period, ld.period);

  const TrajectorySpec force = parse(json::parse(R"({"partner": {"type": "force"}})"));
  const ForceSignalSpec fd;
  const auto& f = std::get<ForceSignalSpec>(force.partner.kind);
  EXPECT_EQ(f.kind, ForceSignalKind::sine);
  EXPECT_EQ(f.amplitude, fd.amplitude);
  EXPECT_EQ(f.frequency, fd.frequency);
}

TEST(TrajectorySpec, RejectsUnknownKeysWithTheirPath) {
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "lemniscate", "sizee": 2}})"),
                     "test.json: $.partner.sizee: unknown key");
  EXPECT_PARSE_ERROR(json::parse(R"({"joints": {"type": "hold", "seed": 2}})"),
                     "$.joints.seed: unknown key");
  EXPECT_PARSE_ERROR(json::parse(R"({"joint": {"type": "hold"}})"), "$.joint: unknown key");
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "none", "size": 1}})"),
                     "$.partner.size: unknown key");
  // A parameter of another signal would be silently ignored: rejected too.
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "force", "signal": "sine", "dwell": 1}})"),
                     "$.partner.dwell: unknown key");
}

TEST(TrajectorySpec, RejectsWrongTypes) {
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "lemniscate", "size": "big"}})"),
                     "$.partner.size: expected a number, got \"big\"");
  EXPECT_PARSE_ERROR(
      json::parse(R"({"joints": {"type": "random_interpolated", "waypoints": 2.5}})"),
      "$.joints.waypoints: expected an integer");
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "lemniscate", "centre": [1, 2]}})"),
                     "$.partner.centre: expected an array of 3 numbers");
  EXPECT_PARSE_ERROR(json::parse(R"({"joints": "hold"})"), "$.joints: expected an object");
  EXPECT_PARSE_ERROR(json::parse(R"([1, 2])"), "$: expected an object");
  EXPECT_PARSE_ERROR(json::parse(R"({"joints": {}})"), "$.joints: expected key 'type'");
}

TEST(TrajectorySpec, RejectsOutOfRangeValues) {
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "lemniscate", "size": 0}})"),
                     "$.partner.size: expected a positive number, got 0");
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "lemniscate", "period": -6}})"),
                     "$.partner.period: expected a positive number");
  EXPECT_PARSE_ERROR(json::parse(R"({"joints": {"type": "random_interpolated", "waypoints": 0}})"),
                     "$.joints.waypoints: expected an integer in [1, 1000], got 0");
  EXPECT_PARSE_ERROR(json::parse(R"({"joints": {"type": "random_interpolated", "margin": -0.1}})"),
                     "$.joints.margin: expected a number >= 0");
  EXPECT_PARSE_ERROR(json::parse(R"({"joints": {"type": "random_interpolated", "seed": -1}})"),
                     "$.joints.seed: expected an integer in [0,");
  EXPECT_PARSE_ERROR(
      json::parse(R"({"joints": {"type": "random_interpolated", "max_velocity": 0}})"),
      "$.joints.max_velocity: expected a positive number");
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "force", "amplitude": -1}})"),
                     "$.partner.amplitude: expected a number >= 0");
  EXPECT_PARSE_ERROR(
      json::parse(R"({"partner": {"type": "force", "signal": "multisine", "components": 101}})"),
      "$.partner.components: expected an integer in [1, 100]");
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "force", "direction": [0, 0, 0]}})"),
                     "$.partner.direction: expected a non-zero vector");
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "force", "signal": "prbs", "dwell": 0}})"),
                     "$.partner.dwell: expected a positive number");
}

TEST(TrajectorySpec, RejectsBadChoices) {
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "lemniscate", "plane": "xx"}})"),
                     "$.partner.plane: expected one of 'xy', 'xz', 'yz', got \"xx\"");
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "lemniscate", "shape": "circle"}})"),
                     "$.partner.shape: expected one of 'bernoulli', 'gerono'");
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "spring"}})"),
                     "$.partner.type: expected one of 'none', 'lemniscate', 'force'");
  EXPECT_PARSE_ERROR(json::parse(R"({"partner": {"type": "force", "signal": "square"}})"),
                     "$.partner.signal: expected one of");
}

TEST(TrajectorySpec, LoadsAFileAndNamesItInErrors) {
  EXPECT_THROW(load_trajectory_spec("/nonexistent/spec.json"), config::ConfigError);

  const std::string path = ::testing::TempDir() + "generator_trajectory_spec_test.json";
  {
    std::ofstream out(path);
    out << R"({"joints": {"type": "hold"},
               "partner": {"type": "force", "signal": "sine", "frequency": 0.0}})";
  }
  try {
    load_trajectory_spec(path);
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": $.partner.frequency: expected a positive"),
              std::string::npos)
        << e.what();
  }
  {
    std::ofstream out(path);
    out << R"({"partner": {"type": "lemniscate", "size": 0.2}})";
  }
  EXPECT_EQ(std::get<LemniscateSpec>(load_trajectory_spec(path).partner.kind).size, 0.2);
  std::remove(path.c_str());
}

TEST(SampleTrajectory, RandomJointsWithALemniscatePartner) {
  const TrajectorySpec spec = parse(json::parse(
      R"({"joints": {"type": "random_interpolated", "seed": 3},
          "partner": {"type": "lemniscate", "size": 0.5, "period": 6.0}})"));
  const SamplingContext c = make_context();
  const SampledTrajectory s = sample_trajectory(spec, c);
  EXPECT_EQ(s.steps, 360u);
  EXPECT_EQ(s.joints, 3u);
  EXPECT_EQ(s.control_period, c.control_period);
  EXPECT_EQ(s.q_target.size(), 361u * 3u);
  EXPECT_EQ(s.qd_target.size(), 361u * 3u);
  EXPECT_EQ(s.partner, PartnerKind::path);
  ASSERT_EQ(s.partner_position.size(), 361u);
  ASSERT_EQ(s.partner_velocity.size(), 361u);
  EXPECT_TRUE(s.partner_force.empty());
  for (std::size_t j = 0; j < 3; ++j) EXPECT_EQ(s.target(0, j), c.start[j]);
  // 360 steps of 1/60 s = one revolution: the path closes.
  EXPECT_LT((s.partner_position.front() - s.partner_position.back()).norm(), 1e-12);
  const Lemniscate curve(std::get<LemniscateSpec>(spec.partner.kind));
  EXPECT_EQ(s.partner_position[100], curve.position(100.0 / 60.0));
  EXPECT_EQ(s.partner_velocity[100], curve.velocity(100.0 / 60.0));
}

TEST(SampleTrajectory, HoldJointsWithAForcePartner) {
  const TrajectorySpec spec = parse(json::parse(
      R"({"joints": {"type": "hold"},
          "partner": {"type": "force", "signal": "step", "amplitude": 2.0, "direction": [0, 1, 0],
                      "start_time": 0.5}})"));
  SamplingContext c = make_context();
  c.steps = 120;
  const SampledTrajectory s = sample_trajectory(spec, c);
  EXPECT_EQ(s.partner, PartnerKind::force);
  ASSERT_EQ(s.partner_force.size(), 121u);
  EXPECT_TRUE(s.partner_position.empty());
  for (std::size_t k = 0; k <= 120; ++k) {
    for (std::size_t j = 0; j < 3; ++j) {
      ASSERT_EQ(s.target(k, j), c.start[j]);
      ASSERT_EQ(s.target_velocity(k, j), 0.0);
    }
    const double expected = k >= 30 ? 2.0 : 0.0;  // t_k = k / 60 >= 0.5 from k = 30
    ASSERT_EQ(s.partner_force[k], Eigen::Vector3d(0.0, expected, 0.0)) << k;
  }
}

TEST(SampleTrajectory, NoPartnerLeavesThePartnerSignalsEmpty) {
  const SampledTrajectory s = sample_trajectory(TrajectorySpec{}, make_context());
  EXPECT_EQ(s.partner, PartnerKind::none);
  EXPECT_TRUE(s.partner_position.empty());
  EXPECT_TRUE(s.partner_velocity.empty());
  EXPECT_TRUE(s.partner_force.empty());
  EXPECT_EQ(s.q_target.size(), 361u * 3u);
}

TEST(SampleTrajectory, SeedOverrideChangesTheJointTrajectory) {
  const TrajectorySpec spec =
      parse(json::parse(R"({"joints": {"type": "random_interpolated", "seed": 3}})"));
  SamplingContext c = make_context();
  const SampledTrajectory base = sample_trajectory(spec, c);
  EXPECT_EQ(sample_trajectory(spec, c).q_target, base.q_target);  // reproducible
  c.seed_override = 4;
  const SampledTrajectory other = sample_trajectory(spec, c);
  EXPECT_NE(other.q_target, base.q_target);
  c.seed_override = 3;  // overriding with the spec's own seed changes nothing
  EXPECT_EQ(sample_trajectory(spec, c).q_target, base.q_target);
}

TEST(SampleTrajectory, SeedOverrideChangesThePrbsForce) {
  const TrajectorySpec spec =
      parse(json::parse(R"({"partner": {"type": "force", "signal": "prbs", "seed": 3}})"));
  SamplingContext c = make_context();
  const SampledTrajectory base = sample_trajectory(spec, c);
  c.seed_override = 4;
  EXPECT_NE(sample_trajectory(spec, c).partner_force, base.partner_force);
}

TEST(SampleTrajectory, RejectsAnInconsistentContext) {
  const TrajectorySpec spec;
  SamplingContext c = make_context();
  c.lower.pop_back();
  EXPECT_THROW(sample_trajectory(spec, c), std::invalid_argument);
  c = make_context();
  c.steps = 0;
  EXPECT_THROW(sample_trajectory(spec, c), std::invalid_argument);
  c = make_context();
  c.control_period = 0.0;
  EXPECT_THROW(sample_trajectory(spec, c), std::invalid_argument);
  c = make_context();
  c.start[1] = 2.5;  // above the upper limit
  EXPECT_THROW(sample_trajectory(spec, c), std::invalid_argument);
}

}  // namespace
}  // namespace imp::gen
