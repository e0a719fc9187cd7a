// Random interpolated joint trajectories: limits at every sample, rest at both ends,
// continuity, determinism, input validation.

#include "imp/generator/random_trajectory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace imp::gen {
namespace {

constexpr double kPeriod = 1.0 / 60.0;
constexpr std::size_t kSamples = 361;  // 360 control steps
// q at sample 180 of the default spec with seed 7 (recorded from this implementation).
constexpr double kGoldenMid0 = -0.3966773659928341;
constexpr double kGoldenMid1 = 0.16705928968403838;

struct Arm {
  std::vector<double> start{0.0, 0.5, -0.3};
  std::vector<double> lower{-1.5, -1.0, -2.0};
  std::vector<double> upper{1.5, 2.0, 1.0};
};

JointSamples generate(const RandomTrajectorySpec& spec, const Arm& arm = Arm{}) {
  return random_interpolated_trajectory(spec, arm.start, arm.lower, arm.upper, kPeriod, kSamples);
}

/// Specs that exercise each limit: loose (positions bind), slow (velocity binds),
/// sluggish (acceleration binds), many waypoints (overshoot between waypoints).
std::vector<RandomTrajectorySpec> spec_variety() {
  std::vector<RandomTrajectorySpec> specs;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    RandomTrajectorySpec s;
    s.seed = seed;
    s.waypoints = 1 + seed % 12;
    s.max_velocity = seed % 3 == 0 ? 100.0 : 0.5 + 0.1 * static_cast<double>(seed);
    s.max_acceleration = seed % 4 == 0 ? 1000.0 : 1.0 + 0.5 * static_cast<double>(seed);
    s.margin = 0.05 * static_cast<double>(seed % 5);
    specs.push_back(s);
  }
  return specs;
}

TEST(RandomTrajectory, StaysInsideTheMarginBandAtEverySample) {
  const Arm arm;
  for (const auto& spec : spec_variety()) {
    const JointSamples js = generate(spec, arm);
    ASSERT_EQ(js.samples, kSamples);
    ASSERT_EQ(js.joints, 3u);
    ASSERT_EQ(js.q.size(), kSamples * 3);
    for (std::size_t k = 0; k < js.samples; ++k) {
      for (std::size_t j = 0; j < js.joints; ++j) {
        const double q = js.q[k * js.joints + j];
        ASSERT_GE(q, arm.lower[j] + spec.margin) << "seed " << spec.seed << " k " << k;
        ASSERT_LE(q, arm.upper[j] - spec.margin) << "seed " << spec.seed << " k " << k;
      }
    }
  }
}

TEST(RandomTrajectory, PositionLimitBindsWhenVelocityAndAccelerationAreLoose) {
  // With loose dynamic limits and many waypoints in a narrow band, the spline overshoots
  // between waypoints; the trajectory must still stay inside the band.
  Arm arm;
  arm.start = {0.0};
  arm.lower = {-0.3};
  arm.upper = {0.3};
  RandomTrajectorySpec spec;
  spec.margin = 0.1;
  spec.max_velocity = 1e6;
  spec.max_acceleration = 1e6;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    spec.seed = seed;
    spec.waypoints = 20;
    const JointSamples js = generate(spec, arm);
    double lo = 1.0, hi = -1.0;
    for (double q : js.q) {
      lo = std::min(lo, q);
      hi = std::max(hi, q);
    }
    ASSERT_GE(lo, -0.2) << seed;
    ASSERT_LE(hi, 0.2) << seed;
    EXPECT_GT(hi - lo, 0.1) << seed;  // and it still moves
  }
}

TEST(RandomTrajectory, StartsAtTheStartPostureAndStartsAndEndsAtRest) {
  const Arm arm;
  for (const auto& spec : spec_variety()) {
    const JointSamples js = generate(spec, arm);
    const std::size_t last = (js.samples - 1) * js.joints;
    for (std::size_t j = 0; j < js.joints; ++j) {
      EXPECT_EQ(js.q[j], arm.start[j]);
      EXPECT_EQ(js.qd[j], 0.0);
      EXPECT_EQ(js.qd[last + j], 0.0);
      // The samples next to the ends are nearly at rest too (clamped spline, |qdd| <= amax).
      EXPECT_LE(std::fabs(js.qd[js.joints + j]), spec.max_acceleration * kPeriod + 1e-12);
      EXPECT_LE(std::fabs(js.qd[last - js.joints + j]), spec.max_acceleration * kPeriod + 1e-12);
    }
  }
}

TEST(RandomTrajectory, RespectsVelocityAndAccelerationLimitsAtEverySample) {
  for (const auto& spec : spec_variety()) {
    const JointSamples js = generate(spec);
    for (std::size_t i = 0; i < js.qd.size(); ++i) {
      ASSERT_LE(std::fabs(js.qd[i]), spec.max_velocity) << "seed " << spec.seed << " i " << i;
      ASSERT_LE(std::fabs(js.qdd[i]), spec.max_acceleration) << "seed " << spec.seed << " i " << i;
    }
  }
}

TEST(RandomTrajectory, TightLimitsAreReachedNotJustRespected) {
  // The scaling factor is the largest that satisfies the binding limit: peak |qd| comes
  // within a few percent of vmax (the analytic peak can fall between samples).
  RandomTrajectorySpec spec;
  spec.max_velocity = 0.2;
  spec.max_acceleration = 100.0;
  const JointSamples js = generate(spec);
  double peak = 0.0;
  for (double v : js.qd) peak = std::max(peak, std::fabs(v));
  EXPECT_GT(peak, 0.97 * spec.max_velocity);
}

TEST(RandomTrajectory, IsVelocityContinuous) {
  for (const auto& spec : spec_variety()) {
    const JointSamples js = generate(spec);
    const std::size_t n = js.joints;
    const double spacing =
        static_cast<double>(kSamples - 1) * kPeriod / static_cast<double>(spec.waypoints);
    const double bound = kPeriod * kPeriod / 6.0 * 2.0 * spec.max_acceleration / spacing;
    for (std::size_t k = 1; k + 1 < js.samples; ++k) {
      for (std::size_t j = 0; j < n; ++j) {
        // Central difference of a piecewise cubic: |error| <= h^2 / 6 max|q'''|, and
        // q''' = (qdd(t_i+1) - qdd(t_i)) / spacing <= 2 amax / spacing between knots spaced
        // T / waypoints apart. Measured up to 99.7% of this (rigorous) bound over these specs; 1%
        // and 1e-9 rad/s of slack for rounding.
        const double fd = (js.q[(k + 1) * n + j] - js.q[(k - 1) * n + j]) / (2.0 * kPeriod);
        ASSERT_NEAR(fd, js.qd[k * n + j], 1.01 * bound + 1e-9)
            << "seed " << spec.seed << " k " << k;
      }
    }
    for (std::size_t k = 1; k < js.samples; ++k) {
      for (std::size_t j = 0; j < n; ++j) {
        ASSERT_LE(std::fabs(js.qd[k * n + j] - js.qd[(k - 1) * n + j]),
                  spec.max_acceleration * kPeriod + 1e-12)
            << "seed " << spec.seed << " k " << k;
      }
    }
  }
}

TEST(RandomTrajectory, SameSeedGivesBitIdenticalSamples) {
  RandomTrajectorySpec spec;
  spec.seed = 42;
  const JointSamples a = generate(spec);
  const JointSamples b = generate(spec);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.qd, b.qd);
  EXPECT_EQ(a.qdd, b.qdd);
}

TEST(RandomTrajectory, IsTheSameOnEveryMachine) {
  // Pins the project's own RNG (splitmix64 + xoshiro256**, 53-bit doubles) and the spline:
  // a change of either, or a standard-library dependence, shows here.
  RandomTrajectorySpec spec;
  spec.seed = 7;
  const JointSamples js = generate(spec);
  EXPECT_NEAR(js.q[180 * 3 + 0], kGoldenMid0, 1e-12);
  EXPECT_NEAR(js.q[180 * 3 + 1], kGoldenMid1, 1e-12);
}

TEST(RandomTrajectory, DifferentSeedsGiveDifferentTrajectories) {
  RandomTrajectorySpec spec;
  spec.seed = 1;
  const JointSamples a = generate(spec);
  spec.seed = 2;
  const JointSamples b = generate(spec);
  double diff = 0.0;
  for (std::size_t i = 0; i < a.q.size(); ++i) diff = std::max(diff, std::fabs(a.q[i] - b.q[i]));
  EXPECT_GT(diff, 0.05);
}

TEST(RandomTrajectory, AcceptsAStartWithinTheMarginAndStaysInsideTheLimits) {
  Arm arm;
  arm.start = {-1.45, 0.5, 0.95};  // joints 0 and 2 within 0.2 of a limit
  RandomTrajectorySpec spec;
  spec.margin = 0.2;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    spec.seed = seed;
    const JointSamples js = generate(spec, arm);
    for (std::size_t k = 0; k < js.samples; ++k) {
      for (std::size_t j = 0; j < 3; ++j) {
        ASSERT_GE(js.q[k * 3 + j], arm.lower[j]);
        ASSERT_LE(js.q[k * 3 + j], arm.upper[j]);
      }
    }
  }
}

TEST(RandomTrajectory, RejectsInvalidInputs) {
  const Arm arm;
  const RandomTrajectorySpec spec;
  auto run = [&](const std::vector<double>& start, const std::vector<double>& lower,
                 const std::vector<double>& upper, double period, std::size_t samples) {
    return random_interpolated_trajectory(spec, start, lower, upper, period, samples);
  };
  EXPECT_THROW(run({0.0, 0.0}, arm.lower, arm.upper, kPeriod, kSamples), std::invalid_argument);
  EXPECT_THROW(run(arm.start, {-1.0, -1.0}, arm.upper, kPeriod, kSamples), std::invalid_argument);
  EXPECT_THROW(run(arm.start, arm.lower, {1.5, 2.0, -2.0}, kPeriod, kSamples),
               std::invalid_argument);  // lower >= upper
  EXPECT_THROW(run({0.0, 0.5, 1.5}, arm.lower, arm.upper, kPeriod, kSamples),
               std::invalid_argument);  // start above the upper limit
  EXPECT_THROW(run(arm.start, arm.lower, arm.upper, kPeriod, 1), std::invalid_argument);
  EXPECT_THROW(run(arm.start, arm.lower, arm.upper, 0.0, kSamples), std::invalid_argument);
  EXPECT_THROW(run(arm.start, arm.lower, arm.upper, -kPeriod, kSamples), std::invalid_argument);

  RandomTrajectorySpec bad = spec;
  bad.waypoints = 0;
  EXPECT_THROW(generate(bad, arm), std::invalid_argument);
  bad = spec;
  bad.max_velocity = 0.0;
  EXPECT_THROW(generate(bad, arm), std::invalid_argument);
  bad = spec;
  bad.max_acceleration = -1.0;
  EXPECT_THROW(generate(bad, arm), std::invalid_argument);
  bad = spec;
  bad.margin = 2.0;  // wider than half the range of joint 0
  EXPECT_THROW(generate(bad, arm), std::invalid_argument);

  try {
    run(arm.start, arm.lower, arm.upper, kPeriod, 1);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("samples"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace imp::gen
