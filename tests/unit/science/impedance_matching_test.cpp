// The optimizers against a learning problem with a known answer: one joint coupled by a
// spring and damper to a partner oscillating at a fixed frequency (deploy/scenes/match-1dof*),
// learned gains kp, kd maximising the energy transferred. The analytic optimum is the
// complex-conjugate match of the linearised model (docs/impedance-matching.md); the episode's
// finite length and the physics step move the true optimum of the episode by about 1%
// (tools/impedance_match.py --discrete), so 2% is the tolerance the issue asks for.
#include "matching_problem.hpp"

#include "imp/learner/optimizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace imp::test {
namespace {

// Optimizers search u = (ln kp, ln kd) in a box that spans 100x in each gain.
learn::OptimizerSettings gain_box(std::size_t budget, std::uint64_t seed) {
  learn::OptimizerSettings s;
  s.goal = learn::Goal::maximize;
  s.lower = {std::log(2.0), std::log(0.2)};
  s.upper = {std::log(200.0), std::log(20.0)};
  s.budget = budget;
  s.seed = seed;
  return s;
}

Gains gains_at(const std::vector<double>& u) { return {std::exp(u[0]), std::exp(u[1])}; }

double relative(double value, double reference) { return std::fabs(value / reference - 1.0); }

struct Case {
  std::string algorithm;
  std::size_t budget;
};

// Budgets: what each method needs with margin on these seeds (evaluations to 1% of the optimum
// are in docs/optimizer-benchmarks.md).
const std::vector<Case> kCases = {{"dhc", 250}, {"bobyqa", 80}, {"crs2_lm", 400}, {"cmaes", 250}};

class Matching : public ::testing::TestWithParam<const char*> {};

TEST_P(Matching, EveryOptimizerFindsTheAnalyticGainsWithin2Percent) {
  MatchingProblem problem(GetParam(), "match-1dof");
  const Gains best = problem.analytic();
  for (const Case& c : kCases) {
    for (std::uint64_t seed : {1u, 2u}) {
      auto optimizer = learn::make_optimizer(c.algorithm, gain_box(c.budget, seed));
      learn::run_sequential(*optimizer, [&](const std::vector<double>& u) {
        return problem.energy(gains_at(u));
      });
      const Gains found = gains_at(optimizer->best_x());
      SCOPED_TRACE(c.algorithm + " seed " + std::to_string(seed) + ": kp " +
                   std::to_string(found.kp) + " kd " + std::to_string(found.kd) +
                   " against analytic kp " + std::to_string(best.kp) + " kd " +
                   std::to_string(best.kd));
      EXPECT_LT(relative(found.kp, best.kp), 0.02);
      EXPECT_LT(relative(found.kd, best.kd), 0.02);
      std::printf("%s seed %d: kp %.5f kd %.5f (analytic %.5f %.5f)\n", c.algorithm.c_str(), int(seed), found.kp, found.kd, best.kp, best.kd);
    }
  }
}

// The objective itself peaks at the analytic point: on a grid of ln kp x ln kd with 5%
// spacing centred on the analytic gains, the best node is the centre, i.e. the peak lies
// within half a spacing (2.5%) of the analytic point in both gains. (The discrete episode's
// own optimum is 0.5% / 1.1% away in kp / kd: tools/impedance_match.py --discrete.)
TEST_P(Matching, GridOfTheObjectivePeaksInTheAnalyticCell) {
  MatchingProblem problem(GetParam(), "match-1dof");
  const Gains best = problem.analytic();
  constexpr int kHalf = 7;
  constexpr double kSpacing = 0.05;  // in ln(gain)
  const double kp0 = std::log(best.kp), kd0 = std::log(best.kd);
  double best_value = -1.0;
  int bi = 0, bj = 0;
  for (int i = -kHalf; i <= kHalf; ++i) {
    for (int j = -kHalf; j <= kHalf; ++j) {
      const double v = problem.energy({std::exp(kp0 + i * kSpacing), std::exp(kd0 + j * kSpacing)});
      ASSERT_TRUE(std::isfinite(v));
      if (v > best_value) {
        best_value = v;
        bi = i;
        bj = j;
      }
    }
  }
  // The peak is interior (not at the grid's edge) ...
  EXPECT_LT(std::abs(bi), kHalf);
  EXPECT_LT(std::abs(bj), kHalf);
  // ... and it is the analytic node.
  EXPECT_EQ(bi, 0);
  EXPECT_EQ(bj, 0);
}

// The physics is the linear model integrated by semi-implicit Euler: the optimum of the
// episode matches what tools/impedance_match.py --discrete computes for it, far closer than
// the 1-2% by which the step and the episode's length move it from the analytic point.
//   tools/impedance_match.py deploy/scenes/match-1dof.json deploy/trajectories/match-1dof.json --discrete
//     -> kp 19.7716  kd 2.02231 (4 substeps)
//   tools/impedance_match.py deploy/scenes/match-3link.json deploy/trajectories/match-3link.json
//     --joint J0 --discrete  -> kp 1857.38  kd 513.488
//   tools/impedance_match.py deploy/scenes/match-1dof-body.json deploy/trajectories/match-1dof.json --discrete
//     -> kp 26.8312  kd 1.73312
// (the 3-link arm's J1, J2 servos are fixed; its closed form with them locked, kp 1878.87 and
// kd 450, is what the flexible joints move by 2% and 13%).
TEST(MatchingDiscrete, EpisodeOptimumIsTheDiscreteLinearModelsOptimum) {
  struct Expect {
    const char* scene;
    double kp, kd, tolerance;
    std::vector<double> lower, upper;
  };
  const Expect cases[] = {
      {"match-1dof", 19.7716, 2.02231, 0.001, {std::log(2.0), std::log(0.2)}, {std::log(200.0), std::log(20.0)}},
      {"match-3link", 1857.38, 513.488, 0.005, {std::log(200.0), std::log(20.0)}, {std::log(20000.0), std::log(2000.0)}},
      {"match-1dof-body", 26.8312, 1.73312, 0.001, {std::log(2.0), std::log(0.2)}, {std::log(200.0), std::log(20.0)}},
  };
  for (const Expect& e : cases) {
    MatchingProblem problem(e.scene, std::string(e.scene) == "match-1dof-body" ? "match-1dof" : e.scene);
    learn::OptimizerSettings s = gain_box(120, 1);
    s.lower = e.lower;
    s.upper = e.upper;
    auto optimizer = learn::make_optimizer("bobyqa", s);
    learn::run_sequential(*optimizer, [&](const std::vector<double>& u) {
      return problem.energy(gains_at(u));
    });
    const Gains found = gains_at(optimizer->best_x());
    SCOPED_TRACE(std::string(e.scene) + ": kp " + std::to_string(found.kp) + " kd " +
                 std::to_string(found.kd));
    std::printf("%s: kp %.5f kd %.5f\n", e.scene, found.kp, found.kd);
    EXPECT_LT(relative(found.kp, e.kp), e.tolerance);
    EXPECT_LT(relative(found.kd, e.kd), e.tolerance);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, Matching,
                         ::testing::Values("match-1dof", "match-1dof-gravity", "match-1dof-body"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           std::string s = p.param;
                           for (char& ch : s) ch = ch == '-' ? '_' : ch;
                           return s;
                         });

}  // namespace
}  // namespace imp::test
