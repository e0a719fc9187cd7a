// The causal frequency and phase estimate (policy feature partner_frequency / partner_phase)
// on sampled sines: convergence, an offset, a frequency step, noise near zero, the axis.

#include "imp/policy/oscillation_estimator.hpp"
#include "imp/policy/policy.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::policy {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1.0 / 60.0;

TEST(OscillationEstimator, ConvergesToASinesFrequencyAndPhaseDespiteAnOffset) {
  OscillationEstimator e;
  const double f = 1.3;
  EXPECT_EQ(e.frequency(), 0.0);
  for (int k = 0; k <= 300; ++k) {
    const double t = k * kDt;
    e.observe(t, Eigen::Vector3d(0.0, 2.0 * std::sin(2 * kPi * f * t) + 0.5, 0.1), {});
    if (t > 2.0) {
      EXPECT_NEAR(e.frequency(), f, 0.01 * f) << "t = " << t;
    }
  }
  // The offset moves the crossings (phase), not the period; its phase error is asin(0.25).
  const double t = 300 * kDt;
  const double truth = std::fmod(2 * kPi * f * t + std::asin(0.25), 2 * kPi);
  const double error = std::remainder(e.phase() - truth, 2 * kPi);
  EXPECT_LT(std::fabs(error), 0.05);
}

TEST(OscillationEstimator, FollowsAFrequencyStepWithinOnePeriod) {
  OscillationEstimator e;
  double phase = 0.0;
  for (int k = 0; k <= 600; ++k) {
    const double t = k * kDt;
    const double f = t < 4.0 ? 1.0 : 2.0;
    e.observe(t, Eigen::Vector3d(std::sin(phase), 0.0, 0.0), {});
    phase += 2 * kPi * f * kDt;
    if (t > 3.5 && t < 4.0) {
      EXPECT_NEAR(e.frequency(), 1.0, 0.01);
    }
    if (t > 4.0 + 1.0 / 1.0 + 0.5 / 2.0) {  // one old period plus a new half period
      EXPECT_NEAR(e.frequency(), 2.0, 0.02) << "t = " << t;
    }
  }
}

TEST(OscillationEstimator, IgnoresChatterInsideTheHysteresisBand) {
  OscillationEstimator e;
  for (int k = 0; k <= 600; ++k) {
    const double t = k * kDt;
    // A 0.5 Hz sine with +-0.02 alternating chatter: without hysteresis every sample near
    // the crossings would count.
    const double chatter = (k % 2 == 0 ? 0.02 : -0.02);
    e.observe(t, Eigen::Vector3d(std::sin(2 * kPi * 0.5 * t) + chatter, 0.0, 0.0), {});
  }
  EXPECT_EQ(e.crossings(), 10);  // 10 s of 0.5 Hz
  EXPECT_NEAR(e.frequency(), 0.5, 0.01);
}

TEST(OscillationEstimator, PicksTheComponentThatMovesTheJointsNotTheLargest) {
  // The Gerono partner: x at f drives the joint; y at 2 f, three times larger, moves nothing.
  OscillationEstimator e;
  for (int k = 0; k <= 300; ++k) {
    const double t = k * kDt;
    const Eigen::Vector3d force(std::sin(2 * kPi * t), 3.0 * std::sin(4 * kPi * t), 0.0);
    e.observe(t, force, {0.2 * std::sin(2 * kPi * t + 0.3)});
  }
  EXPECT_NEAR(e.frequency(), 1.0, 0.01);
  OscillationEstimator still;  // without joint motion the largest component wins
  for (int k = 0; k <= 300; ++k) {
    const double t = k * kDt;
    still.observe(t, Eigen::Vector3d(std::sin(2 * kPi * t), 3.0 * std::sin(4 * kPi * t), 0.0), {0.0});
  }
  EXPECT_NEAR(still.frequency(), 2.0, 0.02);
}

TEST(OscillationEstimator, NoSignalMeansUnknown) {
  OscillationEstimator e;
  for (int k = 0; k < 100; ++k) e.observe(k * kDt, Eigen::Vector3d::Zero(), {0.0});
  EXPECT_EQ(e.frequency(), 0.0);
  EXPECT_EQ(e.phase(), 0.0);
}

TEST(PolicyFeatures, PartnerFeaturesComeFromTheEstimate) {
  PolicySpec spec;
  spec.inputs = {Feature::partner_frequency, Feature::partner_phase};
  spec.outputs = {OutputMapping{}};
  const Policy policy(spec, 1);
  EXPECT_EQ(policy.network().input_count(), 3u);
  FeatureState state;
  std::vector<double> q{0.0}, qd{0.0}, target{0.0};
  std::vector<double> in;
  for (int k = 0; k <= 240; ++k) {
    physics::StepObservation obs;
    obs.time = k * kDt;
    obs.q = &q;
    obs.qd = &qd;
    obs.q_target = &target;
    obs.interaction_force = Eigen::Vector3d(std::cos(2 * kPi * 1.5 * obs.time), 0.0, 0.0);
    in = policy.features(obs, state);
  }
  ASSERT_EQ(in.size(), 3u);
  EXPECT_NEAR(in[0], 1.5, 0.015);
  EXPECT_NEAR(in[1] * in[1] + in[2] * in[2], 1.0, 1e-12);
  EXPECT_EQ(in[0], state.oscillation.frequency());
}

}  // namespace
}  // namespace imp::policy
