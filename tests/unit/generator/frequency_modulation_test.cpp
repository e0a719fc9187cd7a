// Non-stationary partners: the lemniscate's frequency schedule (chirp, steps), its seeded
// times and rates, the analytic velocity against the position's derivative, and the spec keys.

#include "imp/generator/frequency_modulation.hpp"
#include "imp/generator/lemniscate.hpp"
#include "imp/generator/trajectory_spec.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

namespace imp::gen {
namespace {

using nlohmann::json;

FrequencyModulation chirp(double start_lo, double start_hi, double duration, std::uint64_t seed) {
  FrequencyModulation m;
  m.kind = FrequencyModulationKind::chirp;
  m.end_period = 0.5;
  m.start_time = {start_lo, start_hi};
  m.duration = {duration, duration};
  m.seed = seed;
  return m;
}

/// Integral of the schedule's frequency by the midpoint rule (independent of cycles()).
double numeric_cycles(const FrequencySchedule& s, double t) {
  const int n = 200000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += s.frequency((i + 0.5) * t / n);
  return sum * t / n;
}

TEST(FrequencySchedule, ChirpHoldsSweepsLinearlyAndHolds) {
  const FrequencySchedule s(1.0, chirp(2.0, 2.0, 4.0, 1));
  EXPECT_DOUBLE_EQ(s.frequency(0.0), 1.0);
  EXPECT_DOUBLE_EQ(s.frequency(1.99), 1.0);
  EXPECT_NEAR(s.frequency(3.0), 1.25, 1e-12);  // a quarter of the way from 1 Hz to 2 Hz
  EXPECT_NEAR(s.frequency(5.0), 1.75, 1e-12);
  EXPECT_DOUBLE_EQ(s.frequency(6.0), 2.0);
  EXPECT_DOUBLE_EQ(s.frequency(11.0), 2.0);
  // Exact phase: 2 s at 1 Hz + 4 s averaging 1.5 Hz + 2 s at 2 Hz = 12 revolutions at 8 s.
  EXPECT_NEAR(s.cycles(8.0), 12.0, 1e-12);
  for (double t : {0.7, 2.5, 4.1, 6.0, 9.3}) EXPECT_NEAR(s.cycles(t), numeric_cycles(s, t), 1e-8);
}

TEST(FrequencySchedule, StepsJumpAtSeededTimesInsideTheDwellRange) {
  FrequencyModulation m;
  m.kind = FrequencyModulationKind::steps;
  m.periods = {0.5, 0.8};
  m.dwell = {2.0, 4.0};
  m.seed = 9;
  const FrequencySchedule s(1.0, m);
  ASSERT_EQ(s.knots().size(), 5u);  // start + a jump (two knots) per period
  const double t1 = s.knots()[1].time;
  const double t2 = s.knots()[3].time;
  EXPECT_GE(t1, 2.0);
  EXPECT_LT(t1, 4.0);
  EXPECT_GE(t2 - t1, 2.0);
  EXPECT_LT(t2 - t1, 4.0);
  EXPECT_DOUBLE_EQ(s.frequency(t1 - 1e-9), 1.0);
  EXPECT_DOUBLE_EQ(s.frequency(t1), 2.0);
  EXPECT_DOUBLE_EQ(s.frequency(t2 + 1e-9), 1.25);
  EXPECT_NEAR(s.cycles(t2 + 1.0), t1 * 1.0 + (t2 - t1) * 2.0 + 1.25, 1e-12);
}

TEST(FrequencySchedule, SeedsDrawDifferentTimesAndTheSameSeedTheSameOnes) {
  std::set<double> starts;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const FrequencySchedule s(1.0, chirp(1.0, 5.0, 3.0, seed));
    const double start = s.knots()[1].time;
    EXPECT_GE(start, 1.0);
    EXPECT_LT(start, 5.0);
    starts.insert(start);
    EXPECT_EQ(start, FrequencySchedule(1.0, chirp(1.0, 5.0, 3.0, seed)).knots()[1].time);
  }
  EXPECT_EQ(starts.size(), 8u);
}

TEST(FrequencySchedule, RejectsValuesOutOfRange) {
  EXPECT_THROW(FrequencySchedule(0.0, FrequencyModulation{}), std::invalid_argument);
  FrequencyModulation bad = chirp(1.0, 2.0, 3.0, 1);
  bad.duration = {0.0, 0.0};
  EXPECT_THROW(FrequencySchedule(1.0, bad), std::invalid_argument);
  FrequencyModulation no_steps;
  no_steps.kind = FrequencyModulationKind::steps;
  EXPECT_THROW(FrequencySchedule(1.0, no_steps), std::invalid_argument);
}

TEST(ModulatedLemniscate, VelocityIsThePositionsDerivative) {
  LemniscateSpec spec;
  spec.shape = LemniscateShape::gerono;
  spec.size = 0.3;
  spec.period = 1.0;
  spec.phase = 0.2;
  spec.modulation = chirp(1.0, 1.0, 3.0, 1);
  const Lemniscate curve(spec);
  const double h = 1e-6;
  for (double t : {0.5, 1.5, 2.2, 3.9, 5.0}) {
    const Eigen::Vector3d numeric = (curve.position(t + h) - curve.position(t - h)) / (2.0 * h);
    EXPECT_LT((numeric - curve.velocity(t)).norm(), 1e-6) << "t = " << t;
  }
}

TEST(ModulatedLemniscate, ConstantModulationIsTheStationaryCurveBitForBit) {
  LemniscateSpec plain;
  plain.period = 0.7;
  plain.phase = -1.0;
  LemniscateSpec constant = plain;
  constant.modulation.kind = FrequencyModulationKind::constant;
  const Lemniscate a(plain), b(constant);
  for (double t : {0.0, 0.31, 5.5}) {
    EXPECT_EQ(a.position(t), b.position(t));
    EXPECT_EQ(a.velocity(t), b.velocity(t));
  }
}

TrajectorySpec parse(const json& j) { return parse_trajectory_spec(config::Node(j, "test.json")); }

std::string parse_error(const json& j) {
  try {
    parse(j);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

json lemniscate_with(const json& modulation) {
  return json{{"partner",
               {{"type", "lemniscate"}, {"period", 1.0}, {"modulation", modulation}}}};
}

TEST(ModulationSpec, ParsesChirpAndStepsWithRanges) {
  const TrajectorySpec c = parse(lemniscate_with(
      {{"type", "chirp"}, {"end_period", 0.5}, {"start_time", {1, 5}}, {"duration", 3}, {"seed", 4}}));
  const auto& m = std::get<LemniscateSpec>(c.partner.kind).modulation;
  EXPECT_EQ(m.kind, FrequencyModulationKind::chirp);
  EXPECT_EQ(m.end_period, 0.5);
  EXPECT_EQ(m.start_time.lo, 1.0);
  EXPECT_EQ(m.start_time.hi, 5.0);
  EXPECT_EQ(m.duration.lo, 3.0);
  EXPECT_EQ(m.duration.hi, 3.0);
  EXPECT_EQ(m.seed, 4u);
  const TrajectorySpec s =
      parse(lemniscate_with({{"type", "steps"}, {"periods", {0.5, 0.75}}, {"dwell", {2, 4}}}));
  const auto& ms = std::get<LemniscateSpec>(s.partner.kind).modulation;
  EXPECT_EQ(ms.kind, FrequencyModulationKind::steps);
  EXPECT_EQ(ms.periods.size(), 2u);
}

TEST(ModulationSpec, ErrorsNameThePath) {
  auto has = [](const std::string& message, const std::string& fragment) {
    return message.find(fragment) != std::string::npos;
  };
  EXPECT_TRUE(has(parse_error(lemniscate_with({{"type", "chirp"}, {"duration", {3, 2}}})),
                  "$.partner.modulation.duration"));
  EXPECT_TRUE(has(parse_error(lemniscate_with({{"type", "chirp"}, {"duration", {1, 2, 3}}})),
                  "range [lo, hi]"));
  EXPECT_TRUE(has(parse_error(lemniscate_with({{"type", "steps"}, {"periods", {0.5, -1}}})),
                  "$.partner.modulation.periods[1]"));
  EXPECT_TRUE(has(parse_error(lemniscate_with({{"type", "steps"}, {"end_period", 1}})),
                  "end_period"));
  EXPECT_TRUE(has(parse_error(lemniscate_with({{"type", "wobble"}})), "$.partner.modulation.type"));
}

TEST(ModulationSpec, SeedOverrideRedrawsTheTimes) {
  const TrajectorySpec spec = parse(lemniscate_with(
      {{"type", "steps"}, {"periods", {0.5}}, {"dwell", {1, 4}}, {"seed", 1}}));
  SamplingContext c;
  c.steps = 360;
  c.start = {0.0};
  c.lower = {-1.0};
  c.upper = {1.0};
  const SampledTrajectory a = sample_trajectory(spec, c);
  c.seed_override = 1;
  const SampledTrajectory same = sample_trajectory(spec, c);
  c.seed_override = 2;
  const SampledTrajectory other = sample_trajectory(spec, c);
  EXPECT_EQ(a.partner_position, same.partner_position);
  EXPECT_NE(a.partner_position, other.partner_position);
}

}  // namespace
}  // namespace imp::gen
