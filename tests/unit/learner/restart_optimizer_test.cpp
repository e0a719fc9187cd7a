// The restart wrapper around NLopt's local methods: the whole budget is used, the best over
// all runs is kept, save/restore after a restart continues bit-identically.
#include "imp/learner/optimizer.hpp"
#include "optimizer_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace imp::learn {
namespace {

using test::box;

double rastrigin(const std::vector<double>& x) {
  double s = 10.0 * static_cast<double>(x.size());
  for (double v : x) s += v * v - 10.0 * std::cos(2.0 * M_PI * v);
  return s;
}

struct Trace {
  std::vector<std::vector<double>> points;
  std::vector<double> values;
};

void step(Optimizer& opt, Trace& t) {
  const auto c = opt.ask();
  ASSERT_TRUE(c);
  t.points.push_back(c->x);
  t.values.push_back(rastrigin(c->x));
  opt.tell(c->id, t.values.back());
}

TEST(RestartOptimizer, LocalMethodsUseTheWholeBudgetAndKeepTheBest) {
  for (const char* alg : {"bobyqa", "neldermead", "sbplx"}) {
    OptimizerSettings once = box(2, -5.12, 5.12, 3000, 4);
    once.parameters = {{"restart", false}};
    auto single = make_optimizer(alg, once);
    std::size_t single_calls = 0;
    run_sequential(*single, [&](const std::vector<double>& x) { return ++single_calls, rastrigin(x); });
    EXPECT_LT(single_calls, 3000u) << alg << ": one run converges early";

    auto restarted = make_optimizer(alg, box(2, -5.12, 5.12, 3000, 4));
    std::size_t calls = 0;
    double best_seen = 1e300;
    run_sequential(*restarted, [&](const std::vector<double>& x) {
      ++calls;
      best_seen = std::min(best_seen, rastrigin(x));
      return rastrigin(x);
    });
    EXPECT_EQ(calls, 3000u) << alg;
    EXPECT_GT(restarted->progress().restarts, 0u) << alg;
    EXPECT_EQ(restarted->best_value(), best_seen) << alg;
    EXPECT_EQ(rastrigin(restarted->best_x()), restarted->best_value()) << alg;
    EXPECT_LE(restarted->best_value(), single->best_value()) << alg;  // the first run is the same
  }
}

TEST(RestartOptimizer, RestoredAfterARestartContinuesBitIdentically) {
  auto whole = make_optimizer("bobyqa", box(2, -5.12, 5.12, 500, 7));
  Trace full;
  while (!whole->done()) step(*whole, full);
  ASSERT_GT(whole->progress().restarts, 1u);

  auto first = make_optimizer("bobyqa", box(2, -5.12, 5.12, 500, 7));
  Trace resumed;
  while (first->progress().restarts < 2) step(*first, resumed);
  for (int i = 0; i < 3; ++i) step(*first, resumed);
  const std::string text = first->save().dump();
  auto second = make_optimizer("bobyqa", box(2, -5.12, 5.12, 500, 7));
  second->restore(nlohmann::json::parse(text));
  while (!second->done()) step(*second, resumed);
  EXPECT_EQ(resumed.points, full.points);
  EXPECT_EQ(resumed.values, full.values);
  EXPECT_EQ(second->best_value(), whole->best_value());
  EXPECT_EQ(second->best_x(), whole->best_x());
}

TEST(RestartOptimizer, StopsAtTheTargetAndRejectsBadRestartParameters) {
  OptimizerSettings s = box(2, -5.12, 5.12, 100000, 3);
  s.target = 1e-6;
  auto opt = make_optimizer("bobyqa", s);
  run_sequential(*opt, rastrigin);
  EXPECT_LE(opt->best_value(), 1e-6);
  EXPECT_LT(opt->progress().evaluations, 100000u);
  OptimizerSettings bad = box(2, -1, 1, 10);
  bad.parameters = {{"restart", "yes"}};
  EXPECT_THROW(make_optimizer("bobyqa", bad), std::invalid_argument);
  bad.parameters = {{"restart", true}};
  EXPECT_THROW(make_optimizer("crs2_lm", bad), std::invalid_argument);
  EXPECT_THROW(make_optimizer("dhc", bad), std::invalid_argument);
}

}  // namespace
}  // namespace imp::learn
