// Lemniscate paths: closure, extent, analytic velocity, plane choice.

#include "imp/generator/lemniscate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace imp::gen {
namespace {

LemniscateSpec make_spec(LemniscateShape shape) {
  LemniscateSpec spec;
  spec.shape = shape;
  spec.centre = {0.3, -0.2, 1.1};
  spec.size = 0.5;
  spec.period = 6.0;
  spec.phase = 0.4;
  return spec;
}

class LemniscateShapes : public ::testing::TestWithParam<LemniscateShape> {};

TEST_P(LemniscateShapes, ClosesAfterOnePeriod) {
  const Lemniscate curve(make_spec(GetParam()));
  const Eigen::Vector3d a = curve.position(0.0);
  const Eigen::Vector3d b = curve.position(6.0);
  EXPECT_LT((a - b).norm(), 1e-12);
  EXPECT_LT((curve.velocity(0.0) - curve.velocity(6.0)).norm(), 1e-12);
  // ... and not before: half a period away the point is elsewhere.
  EXPECT_GT((curve.position(3.0) - a).norm(), 0.1);
}

TEST_P(LemniscateShapes, StaysInsideTheBoxAroundTheCentre) {
  const LemniscateSpec spec = make_spec(GetParam());
  const Lemniscate curve(spec);
  double max_u = 0.0;
  for (int k = 0; k <= 10000; ++k) {
    const double t = 6.0 * k / 10000.0;
    const Eigen::Vector3d d = curve.position(t) - spec.centre;
    EXPECT_LE(std::fabs(d.dot(spec.axis_u)), spec.size + 1e-15);
    EXPECT_LE(std::fabs(d.dot(spec.axis_v)), spec.size + 1e-15);
    max_u = std::max(max_u, std::fabs(d.dot(spec.axis_u)));
  }
  // The curve reaches the half-width a along its long axis (at s = 0, pi).
  EXPECT_NEAR(max_u, spec.size, 1e-6);
}

TEST_P(LemniscateShapes, VelocityMatchesCentralFiniteDifference) {
  const Lemniscate curve(make_spec(GetParam()));
  // Central difference error ~ h^2/6 |x'''| + eps |x| / h: with h = 1e-5 s both terms are
  // ~1e-10 m/s here (measured max 1.3e-10 Bernoulli, 1.0e-10 Gerono); 1e-8 leaves room and
  // still catches a wrong chain rule (speeds are ~0.5 m/s).
  const double h = 1e-5;
  double worst = 0.0;
  for (int k = 0; k <= 600; ++k) {
    const double t = 6.0 * k / 600.0 + 0.0013;
    const Eigen::Vector3d fd = (curve.position(t + h) - curve.position(t - h)) / (2.0 * h);
    worst = std::max(worst, (fd - curve.velocity(t)).norm());
  }
  EXPECT_LT(worst, 1e-8);
}

INSTANTIATE_TEST_SUITE_P(BothShapes, LemniscateShapes,
                         ::testing::Values(LemniscateShape::bernoulli, LemniscateShape::gerono),
                         [](const ::testing::TestParamInfo<LemniscateShape>& param_info) {
                           return param_info.param == LemniscateShape::bernoulli ? "bernoulli"
                                                                                 : "gerono";
                         });

TEST(Lemniscate, MotionStaysInThePlaneOfItsAxes) {
  LemniscateSpec spec = make_spec(LemniscateShape::bernoulli);
  spec.axis_u = Eigen::Vector3d::UnitY();
  spec.axis_v = Eigen::Vector3d::UnitZ();
  const Lemniscate curve(spec);
  double span_y = 0.0, span_z = 0.0;
  for (int k = 0; k < 100; ++k) {
    const double t = 0.06 * k;
    const Eigen::Vector3d d = curve.position(t) - spec.centre;
    EXPECT_EQ(d.x(), 0.0);
    EXPECT_EQ(curve.velocity(t).x(), 0.0);
    span_y = std::max(span_y, std::fabs(d.y()));
    span_z = std::max(span_z, std::fabs(d.z()));
  }
  EXPECT_GT(span_y, 0.4);  // the long axis spans a = 0.5
  EXPECT_GT(span_z, 0.1);  // the short axis: up to a / (2 sqrt 2) ~ 0.18 for Bernoulli
}

TEST(Lemniscate, BernoulliAndGeronoDifferInShape) {
  const Lemniscate b(make_spec(LemniscateShape::bernoulli));
  const Lemniscate g(make_spec(LemniscateShape::gerono));
  // Gerono's lobes are taller: its v extent is a / 2, Bernoulli's a / (2 sqrt 2).
  double vb = 0.0, vg = 0.0;
  for (int k = 0; k <= 6000; ++k) {
    const double t = 6.0 * k / 6000.0;
    vb = std::max(vb, std::fabs(b.position(t).z() - 1.1));
    vg = std::max(vg, std::fabs(g.position(t).z() - 1.1));
  }
  EXPECT_NEAR(vg, 0.25, 1e-6);
  EXPECT_NEAR(vb, 0.5 / (2.0 * std::sqrt(2.0)), 1e-6);
}

TEST(Lemniscate, RejectsNonPositivePeriod) {
  LemniscateSpec spec;
  spec.period = 0.0;
  EXPECT_THROW(Lemniscate{spec}, std::invalid_argument);
}

}  // namespace
}  // namespace imp::gen
