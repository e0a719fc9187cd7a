// Benchmark force signals: bounds, start time, frequencies, PRBS structure, direction.

#include "imp/generator/force_signal.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

namespace imp::gen {
namespace {

ForceSignalSpec make_spec(ForceSignalKind kind) {
  ForceSignalSpec spec;
  spec.kind = kind;
  spec.amplitude = 3.0;
  spec.start_time = 0.5;
  spec.frequency = 0.5;
  spec.end_frequency = 2.0;
  spec.duration = 4.0;
  spec.components = 7;
  spec.dwell = 0.25;
  spec.seed = 11;
  return spec;
}

/// Times of the sign changes of the signal on [t0, t1] (linear interpolation on a dense grid).
std::vector<double> zero_crossings(const ForceSignal& f, double t0, double t1, double dt) {
  std::vector<double> out;
  double prev_t = t0, prev = f.scalar(t0);
  for (double t = t0 + dt; t <= t1; t += dt) {
    const double v = f.scalar(t);
    if ((prev < 0.0 && v >= 0.0) || (prev > 0.0 && v <= 0.0)) {
      out.push_back(prev_t + (t - prev_t) * prev / (prev - v));
    }
    prev_t = t;
    prev = v;
  }
  return out;
}

class EveryKind : public ::testing::TestWithParam<ForceSignalKind> {};

TEST_P(EveryKind, IsBoundedByTheAmplitudeOnADenseGrid) {
  const ForceSignal f(make_spec(GetParam()));
  double peak = 0.0;
  for (int k = 0; k <= 200000; ++k) {
    const double t = 20.0 * k / 200000.0;
    const double v = f.scalar(t);
    ASSERT_LE(std::fabs(v), 3.0) << "t = " << t;
    peak = std::max(peak, std::fabs(v));
  }
  EXPECT_GT(peak, 0.5 * 3.0);  // and it is not trivially small
}

TEST_P(EveryKind, IsZeroBeforeTheStartTime) {
  const ForceSignal f(make_spec(GetParam()));
  for (int k = 0; k < 1000; ++k) {
    const double t = -1.0 + 1.5 * k / 1000.0;  // [-1, 0.5)
    ASSERT_EQ(f.scalar(t), 0.0) << "t = " << t;
    ASSERT_EQ(f.force(t), Eigen::Vector3d::Zero());
  }
}

TEST_P(EveryKind, IsDeterministic) {
  const ForceSignal a(make_spec(GetParam()));
  const ForceSignal b(make_spec(GetParam()));
  for (int k = 0; k < 2000; ++k) {
    const double t = 0.01 * k;
    ASSERT_EQ(a.scalar(t), b.scalar(t));
    ASSERT_EQ(a.scalar(t), a.scalar(t));
  }
}

INSTANTIATE_TEST_SUITE_P(AllKinds, EveryKind,
                         ::testing::Values(ForceSignalKind::step, ForceSignalKind::sine,
                                           ForceSignalKind::chirp, ForceSignalKind::multisine,
                                           ForceSignalKind::prbs),
                         [](const ::testing::TestParamInfo<ForceSignalKind>& param_info) {
                           switch (param_info.param) {
                             case ForceSignalKind::step:
                               return "step";
                             case ForceSignalKind::sine:
                               return "sine";
                             case ForceSignalKind::chirp:
                               return "chirp";
                             case ForceSignalKind::multisine:
                               return "multisine";
                             case ForceSignalKind::prbs:
                               return "prbs";
                           }
                           return "unknown";
                         });

TEST(ForceSignal, StepIsTheAmplitudeFromTheStartTime) {
  const ForceSignal f(make_spec(ForceSignalKind::step));
  EXPECT_EQ(f.scalar(0.4999), 0.0);
  EXPECT_EQ(f.scalar(0.5), 3.0);
  EXPECT_EQ(f.scalar(100.0), 3.0);
}

TEST(ForceSignal, SineHasThePeriodOfItsFrequency) {
  const ForceSignal f(make_spec(ForceSignalKind::sine));  // 0.5 Hz from t = 0.5
  for (int k = 0; k < 500; ++k) {
    const double t = 0.5 + 0.013 * k;
    ASSERT_NEAR(f.scalar(t + 2.0), f.scalar(t), 1e-12);
  }
  EXPECT_NEAR(f.scalar(0.5 + 0.5), 3.0, 1e-12);  // quarter period: the crest
  const auto zc = zero_crossings(f, 0.6, 10.4, 1e-3);
  ASSERT_EQ(zc.size(), 9u);  // at tau = 1, 2, ..., 9 s
  for (std::size_t i = 1; i < zc.size(); ++i) EXPECT_NEAR(zc[i] - zc[i - 1], 1.0, 1e-6);
}

TEST(ForceSignal, ChirpReachesItsEndFrequency) {
  const ForceSignalSpec spec = make_spec(ForceSignalKind::chirp);  // 0.5 -> 2 Hz over 4 s
  const ForceSignal f(spec);
  // After the sweep (t > 0.5 + 4) it holds 2 Hz: half-period 0.25 s between crossings.
  const auto after = zero_crossings(f, 4.6, 8.0, 1e-4);
  ASSERT_GE(after.size(), 10u);
  for (std::size_t i = 1; i < after.size(); ++i) EXPECT_NEAR(after[i] - after[i - 1], 0.25, 1e-5);
  // Near the end of the sweep, the half-period matches the instantaneous frequency there
  // (within the sweep's change over one half-period: 0.375 Hz/s * 0.25 s ~ 0.1 Hz).
  const auto late = zero_crossings(f, 3.9, 4.5, 1e-4);
  ASSERT_GE(late.size(), 2u);
  const double gap = late.back() - late[late.size() - 2];
  const double mid = 0.5 * (late.back() + late[late.size() - 2]) - spec.start_time;
  const double f_inst = 0.5 + 1.5 * mid / 4.0;
  EXPECT_NEAR(1.0 / (2.0 * gap), f_inst, 0.01);
  // The first crossing after the start: half a cycle of the exactly integrated phase.
  const auto early = zero_crossings(f, 0.51, 2.0, 1e-4);
  ASSERT_GE(early.size(), 1u);
  EXPECT_NEAR(early[0] - 0.5, 0.77485, 1e-3);  // 0.5 tau + 0.1875 tau^2 = 0.5 cycles
}

TEST(ForceSignal, MultisineSumsItsComponents) {
  ForceSignalSpec spec = make_spec(ForceSignalKind::multisine);
  spec.components = 1;
  const ForceSignal single(spec);
  spec.kind = ForceSignalKind::sine;
  const ForceSignal sine(spec);
  for (int k = 0; k < 300; ++k) {  // one component, phase 0: the plain sine
    const double t = 0.5 + 0.03 * k;
    ASSERT_NEAR(single.scalar(t), sine.scalar(t), 1e-12);
  }
}

TEST(ForceSignal, PrbsTakesOnlyPlusOrMinusTheAmplitudeAndSwitchesOnDwellBoundaries) {
  const ForceSignalSpec spec = make_spec(ForceSignalKind::prbs);
  const ForceSignal f(spec);
  int switches = 0;
  std::set<double> values;
  for (int n = 0; n < 40; ++n) {
    const double begin = spec.start_time + n * spec.dwell;
    const double v = f.scalar(begin + 1e-9);
    values.insert(v);
    // Constant inside the dwell interval.
    for (int k = 1; k < 25; ++k) {
      ASSERT_EQ(f.scalar(begin + spec.dwell * k / 25.0), v) << "interval " << n << " k " << k;
    }
    if (n > 0 && f.scalar(begin - 1e-9) != v) ++switches;
  }
  EXPECT_EQ(values, (std::set<double>{-3.0, 3.0}));
  EXPECT_GE(switches, 5);  // an m-sequence switches about every second interval
}

TEST(ForceSignal, PrbsDependsOnItsSeed) {
  ForceSignalSpec spec = make_spec(ForceSignalKind::prbs);
  const ForceSignal a(spec);
  spec.seed = 12;
  const ForceSignal b(spec);
  int differ = 0;
  for (int n = 0; n < 64; ++n) {
    const double t = spec.start_time + (n + 0.5) * spec.dwell;
    if (a.scalar(t) != b.scalar(t)) ++differ;
  }
  EXPECT_GT(differ, 8);
}

TEST(ForceSignal, PrbsIsAPureFunctionOfTime) {
  // Evaluating out of order, or far ahead, gives the same values as in order.
  const ForceSignal f(make_spec(ForceSignalKind::prbs));
  std::vector<double> forward;
  for (int n = 0; n < 100; ++n) forward.push_back(f.scalar(0.5 + (n + 0.5) * 0.25));
  for (int n = 99; n >= 0; --n) {
    (void)f.scalar(1e6);
    ASSERT_EQ(f.scalar(0.5 + (n + 0.5) * 0.25), forward[n]);
  }
}

TEST(ForceSignal, NormalisesItsDirection) {
  ForceSignalSpec spec = make_spec(ForceSignalKind::step);
  spec.direction = {0.0, 3.0, 4.0};
  const ForceSignal f(spec);
  const Eigen::Vector3d force = f.force(1.0);
  EXPECT_NEAR(force.norm(), 3.0, 1e-12);
  EXPECT_NEAR(force.y(), 3.0 * 0.6, 1e-12);
  EXPECT_NEAR(force.z(), 3.0 * 0.8, 1e-12);
}

TEST(ForceSignal, RejectsAZeroDirection) {
  ForceSignalSpec spec = make_spec(ForceSignalKind::sine);
  spec.direction = Eigen::Vector3d::Zero();
  EXPECT_THROW(ForceSignal{spec}, std::invalid_argument);
}

}  // namespace
}  // namespace imp::gen
