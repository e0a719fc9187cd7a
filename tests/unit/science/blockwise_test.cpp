// Block-by-block learning (docs/non-stationary.md, item 7) on functions with a known optimum.

#include "imp/learner/blockwise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace imp::learn {
namespace {

OptimizerSettings box4(std::size_t budget) {
  OptimizerSettings s;
  s.goal = Goal::minimize;
  s.lower.assign(4, -1.0);
  s.upper.assign(4, 1.0);
  s.budget = budget;
  s.seed = 3;
  return s;
}

double separable(const std::vector<double>& x) {
  const double c[4] = {0.3, -0.5, 0.1, 0.7};
  double f = 0.0;
  for (int i = 0; i < 4; ++i) f += (x[i] - c[i]) * (x[i] - c[i]);
  return f;
}

TEST(Blockwise, FindsTheOptimumOfASeparableFunctionBlockByBlock) {
  BlockwiseSettings b;
  b.blocks = {{0, 1}, {2, 3}};
  b.budget_per_block = 150;
  const LearningTrace t = learn_blockwise("dhc", box4(1200), b, separable);
  EXPECT_EQ(t.best_so_far.size(), 1200u);
  EXPECT_LT(t.best_value, 1e-8);
  EXPECT_NEAR(t.best_x[1], -0.5, 1e-4);
  EXPECT_NEAR(t.best_x[3], 0.7, 1e-4);
  for (std::size_t i = 1; i < t.best_so_far.size(); ++i) {
    EXPECT_LE(t.best_so_far[i], t.best_so_far[i - 1]);  // a best-so-far curve
  }
}

TEST(Blockwise, FrozenCoordinatesStayAtTheStartWhileTheirBlockWaits) {
  // Only the first block runs (its budget is the whole budget): the rest keep the start.
  BlockwiseSettings b;
  b.blocks = {{0, 1}, {2, 3}};
  b.budget_per_block = 300;
  OptimizerSettings s = box4(300);
  s.start = {0.0, 0.0, -0.9, -0.9};
  const LearningTrace t = learn_blockwise("dhc", s, b, separable);
  EXPECT_EQ(t.best_x[2], -0.9);
  EXPECT_EQ(t.best_x[3], -0.9);
  EXPECT_NEAR(t.best_x[0], 0.3, 1e-4);
}

TEST(Blockwise, EvaluationsToReachCountsTheFirstHit) {
  LearningTrace t;
  t.best_so_far = {5.0, 3.0, 1.0, 0.5};
  EXPECT_EQ(evaluations_to_reach(t, 1.0, Goal::minimize), 3u);
  EXPECT_EQ(evaluations_to_reach(t, 0.1, Goal::minimize), 0u);
  t.best_so_far = {std::numeric_limits<double>::quiet_NaN(), 2.0};
  EXPECT_EQ(evaluations_to_reach(t, 1.0, Goal::maximize), 2u);
}

TEST(Blockwise, RejectsOverlappingOrOutOfRangeBlocks) {
  BlockwiseSettings b;
  b.blocks = {{0, 1}, {1, 2}};
  EXPECT_THROW(learn_blockwise("dhc", box4(100), b, separable), std::invalid_argument);
  b.blocks = {{0, 4}};
  EXPECT_THROW(learn_blockwise("dhc", box4(100), b, separable), std::invalid_argument);
  b.blocks = {{}};
  EXPECT_THROW(learn_blockwise("dhc", box4(100), b, separable), std::invalid_argument);
}

}  // namespace
}  // namespace imp::learn
