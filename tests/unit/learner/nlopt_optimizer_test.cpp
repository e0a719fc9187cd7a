// NLopt behind ask/tell: convergence, maximisation, bounds, budget, target, determinism,
// save/restore replay (bit for bit), errors, shutdown while the worker is blocked.
#include "imp/learner/nlopt_optimizer.hpp"
#include "optimizer_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <stdexcept>

namespace imp::learn {
namespace {

/// sum_i (i + 1) (x_i - c_i)^2 with c_i = 0.1 (i + 1) - 0.3: minimum 0, off-centre, scaled.
double quadratic(const std::vector<double>& x) {
  double s = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double c = 0.1 * static_cast<double>(i + 1) - 0.3;
    s += static_cast<double>(i + 1) * (x[i] - c) * (x[i] - c);
  }
  return s;
}

using test::box;

struct Trace {
  std::vector<std::vector<double>> x;
  std::vector<double> value;
};

/// Runs `opt` sequentially for at most `max_steps` more evaluations, appending to `trace`.
void drive(Optimizer& opt, Trace& trace, const std::function<double(const std::vector<double>&)>& f,
           std::size_t max_steps = std::numeric_limits<std::size_t>::max()) {
  for (std::size_t i = 0; i < max_steps && !opt.done(); ++i) {
    const auto c = opt.ask();
    if (!c) break;
    EXPECT_EQ(c->id, trace.x.size() + 1);
    const double v = f(c->x);
    trace.x.push_back(c->x);
    trace.value.push_back(v);
    opt.tell(c->id, v);
  }
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(NloptOptimizer, BobyqaMinimisesA5DQuadraticTo1e8Within200Evaluations) {
  auto opt = make_nlopt_optimizer("bobyqa", box(5, -2.0, 2.0, 200));
  Trace t;
  drive(*opt, t, quadratic);
  EXPECT_LE(t.x.size(), 200u);
  EXPECT_LT(opt->best_value(), 1e-8);
  EXPECT_EQ(opt->progress().evaluations, t.x.size());
  EXPECT_EQ(opt->best_value(), quadratic(opt->best_x()));
  EXPECT_EQ(opt->name(), "bobyqa");
}

TEST(NloptOptimizer, MaximizeFindsTheMaximumAndReportsItUnnegated) {
  OptimizerSettings s = box(3, -1.0, 1.0, 300);
  s.goal = Goal::maximize;
  auto opt = make_nlopt_optimizer("bobyqa", s);
  Trace t;
  drive(*opt, t, [](const std::vector<double>& x) { return 3.0 - quadratic(x); });
  double best = -std::numeric_limits<double>::infinity();
  for (double v : t.value) best = std::max(best, v);
  EXPECT_EQ(opt->best_value(), best);
  EXPECT_GT(opt->best_value(), 3.0 - 1e-8);
  EXPECT_LE(opt->best_value(), 3.0);
}

TEST(NloptOptimizer, EveryAskedPointLiesInsideTheBounds) {
  // The unconstrained minimum (the quadratic's centre shifted by 3) lies outside the box, so
  // every method presses against the bounds.
  const auto f = [](const std::vector<double>& x) {
    std::vector<double> y = x;
    for (double& v : y) v -= 3.0;
    return quadratic(y);
  };
  for (const char* alg : {"bobyqa", "crs2_lm", "neldermead", "sbplx"}) {
    OptimizerSettings s = box(4, -1.0, 2.0, 400);
    s.lower[1] = 0.5;  // uneven box
    auto opt = make_nlopt_optimizer(alg, s);
    Trace t;
    drive(*opt, t, f);
    // Nelder-Mead's simplex collapses onto the corner and NLopt stops it after ~18 evaluations.
    EXPECT_GT(t.x.size(), 12u) << alg;
    for (const auto& x : t.x) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        ASSERT_GE(x[i], s.lower[i]) << alg;
        ASSERT_LE(x[i], s.upper[i]) << alg;
      }
    }
    EXPECT_NEAR(opt->best_x()[0], 2.0, 1e-2) << alg;  // at the upper bound
  }
}

TEST(NloptOptimizer, StopsExactlyAtTheBudget) {
  for (const char* alg : {"bobyqa", "crs2_lm", "neldermead", "sbplx"}) {
    auto opt = make_nlopt_optimizer(alg, box(5, -5.0, 5.0, 37));
    Trace t;
    drive(*opt, t, quadratic);
    EXPECT_EQ(t.x.size(), 37u) << alg;
    EXPECT_TRUE(opt->done()) << alg;
    EXPECT_FALSE(opt->ask().has_value()) << alg;
    EXPECT_EQ(opt->progress().evaluations, 37u) << alg;
  }
  auto none = make_nlopt_optimizer("bobyqa", box(2, -1.0, 1.0, 0));
  EXPECT_TRUE(none->done());
  EXPECT_FALSE(none->ask().has_value());
}

TEST(NloptOptimizer, StopsAtTheFirstEvaluationThatReachesTheTarget) {
  OptimizerSettings s = box(5, -2.0, 2.0, 1000);
  s.target = 1e-3;
  auto opt = make_nlopt_optimizer("bobyqa", s);
  Trace t;
  drive(*opt, t, quadratic);
  ASSERT_FALSE(t.value.empty());
  EXPECT_LE(t.value.back(), 1e-3);
  for (std::size_t i = 0; i + 1 < t.value.size(); ++i) EXPECT_GT(t.value[i], 1e-3);
  EXPECT_TRUE(opt->done());
  EXPECT_FALSE(opt->ask().has_value());
}

TEST(NloptOptimizer, SameSeedGivesTheSameSequenceAndAnotherSeedAnother) {
  const auto run = [](std::uint64_t seed) {
    auto opt = make_nlopt_optimizer("crs2_lm", box(3, -5.0, 5.0, 150, seed));
    Trace t;
    drive(*opt, t, quadratic);
    return t;
  };
  const Trace a = run(5), b = run(5), c = run(6);
  ASSERT_EQ(a.x.size(), b.x.size());
  for (std::size_t i = 0; i < a.x.size(); ++i) ASSERT_TRUE(same_bits(a.x[i], b.x[i])) << i;
  EXPECT_FALSE(same_bits(a.x[0], c.x[0]));
}

TEST(NloptOptimizer, InterleavedCrs2RunsMatchSeparateRuns) {
  // Two runs alive at once, driven alternately from this thread: each worker seeds its own
  // (thread-local) NLopt generator, so neither disturbs the other.
  const auto separate = [](std::uint64_t seed) {
    auto opt = make_nlopt_optimizer("crs2_lm", box(3, -5.0, 5.0, 120, seed));
    Trace t;
    drive(*opt, t, quadratic);
    return t;
  };
  const Trace a = separate(11), b = separate(12);
  auto oa = make_nlopt_optimizer("crs2_lm", box(3, -5.0, 5.0, 120, 11));
  auto ob = make_nlopt_optimizer("crs2_lm", box(3, -5.0, 5.0, 120, 12));
  Trace ta, tb;
  while (!oa->done() || !ob->done()) {
    drive(*oa, ta, quadratic, 1);
    drive(*ob, tb, quadratic, 3);
  }
  ASSERT_EQ(ta.x.size(), a.x.size());
  ASSERT_EQ(tb.x.size(), b.x.size());
  for (std::size_t i = 0; i < a.x.size(); ++i) ASSERT_TRUE(same_bits(ta.x[i], a.x[i])) << i;
  for (std::size_t i = 0; i < b.x.size(); ++i) ASSERT_TRUE(same_bits(tb.x[i], b.x[i])) << i;
}

TEST(NloptOptimizer, SaveRestoreContinuesBitForBitLikeAnUninterruptedRun) {
  for (const char* alg : {"bobyqa", "crs2_lm", "neldermead", "sbplx"}) {
    const OptimizerSettings s = box(4, -3.0, 3.0, 160, 9);
    auto whole = make_nlopt_optimizer(alg, s);
    Trace full;
    drive(*whole, full, quadratic);

    auto first = make_nlopt_optimizer(alg, s);
    Trace split;
    drive(*first, split, quadratic, 23);
    ASSERT_EQ(split.x.size(), 23u);
    // Through text, as a checkpoint file would go.
    const auto saved = nlohmann::json::parse(first->save().dump());
    first.reset();

    auto second = make_nlopt_optimizer(alg, s);
    second->restore(saved);
    EXPECT_EQ(second->progress().evaluations, 23u) << alg;
    drive(*second, split, quadratic);

    ASSERT_EQ(split.x.size(), full.x.size()) << alg;
    for (std::size_t i = 0; i < full.x.size(); ++i) {
      ASSERT_TRUE(same_bits(split.x[i], full.x[i])) << alg << " evaluation " << i + 1;
    }
    EXPECT_EQ(second->best_value(), whole->best_value()) << alg;
    EXPECT_TRUE(same_bits(second->best_x(), whole->best_x())) << alg;
  }
}

TEST(NloptOptimizer, CandidateInFlightAtSaveIsAskedAgainAfterRestore) {
  const OptimizerSettings s = box(3, -1.0, 1.0, 50);
  auto opt = make_nlopt_optimizer("bobyqa", s);
  Trace t;
  drive(*opt, t, quadratic, 5);
  const auto in_flight = opt->ask();
  ASSERT_TRUE(in_flight.has_value());
  EXPECT_FALSE(opt->ask().has_value());  // one at a time
  const auto saved = opt->save();
  auto restored = make_nlopt_optimizer("bobyqa", s);
  restored->restore(saved);
  const auto again = restored->ask();
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->id, in_flight->id);
  EXPECT_TRUE(same_bits(again->x, in_flight->x));
}

TEST(NloptOptimizer, RestoreOfADifferentRunThrows) {
  OptimizerSettings s = box(3, -1.0, 1.0, 50);
  auto opt = make_nlopt_optimizer("bobyqa", s);
  Trace t;
  drive(*opt, t, quadratic, 10);
  const auto saved = opt->save();

  s.start = {0.5, 0.5, 0.5};  // a different first point: replay diverges at once
  auto other = make_nlopt_optimizer("bobyqa", s);
  EXPECT_THROW(other->restore(saved), std::runtime_error);

  auto sbplx = make_nlopt_optimizer("sbplx", box(3, -1.0, 1.0, 50));
  EXPECT_THROW(sbplx->restore(saved), std::invalid_argument);  // other algorithm
  auto small = make_nlopt_optimizer("bobyqa", box(3, -1.0, 1.0, 5));
  EXPECT_THROW(small->restore(saved), std::invalid_argument);  // more than its budget
  EXPECT_THROW(opt->restore(nlohmann::json::array()), std::invalid_argument);
}

TEST(NloptOptimizer, NonFiniteValuesCountAsTheWorst) {
  auto opt = make_nlopt_optimizer("bobyqa", box(2, -1.0, 1.0, 60));
  std::size_t calls = 0;
  Trace t;
  drive(*opt, t, [&](const std::vector<double>& x) {
    ++calls;
    return calls % 3 == 1 ? std::numeric_limits<double>::quiet_NaN() : quadratic(x);
  });
  EXPECT_TRUE(std::isfinite(opt->best_value()));
  EXPECT_GT(t.x.size(), 10u);
  const auto saved = opt->save();  // JSON has no NaN/inf: stored as null
  EXPECT_TRUE(saved["evaluations"][0]["value"].is_null());
}

TEST(NloptOptimizer, StaleTellsAreIgnoredAndUnknownIdsThrow) {
  auto opt = make_nlopt_optimizer("bobyqa", box(2, -1.0, 1.0, 60));
  const auto a = opt->ask();
  ASSERT_TRUE(a.has_value());
  EXPECT_THROW(opt->tell(a->id + 1, 1.0), std::invalid_argument);
  EXPECT_THROW(opt->tell(0, 1.0), std::invalid_argument);
  opt->tell(a->id, quadratic(a->x));
  opt->tell(a->id, -100.0);  // already committed: ignored
  EXPECT_EQ(opt->progress().evaluations, 1u);
  EXPECT_EQ(opt->best_value(), quadratic(a->x));
}

TEST(NloptOptimizer, DestroyingWhileTheWorkerWaitsForATellReturns) {
  auto opt = make_nlopt_optimizer("crs2_lm", box(3, -1.0, 1.0, 1000));
  ASSERT_TRUE(opt->ask().has_value());
  opt.reset();  // must not hang: the worker is woken and NLopt is force-stopped
  SUCCEED();
}

TEST(NloptOptimizer, UnknownAlgorithmParameterOrBadBoxThrows) {
  EXPECT_THROW(make_nlopt_optimizer("newuoa", box(2, -1.0, 1.0, 10)), std::invalid_argument);
  OptimizerSettings s = box(2, -1.0, 1.0, 10);
  s.parameters = {{"initial_stp", 0.1}};
  try {
    make_nlopt_optimizer("bobyqa", s);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("initial_stp"), std::string::npos) << e.what();
  }
  s.parameters = {{"initial_step", 0.0}};
  EXPECT_THROW(make_nlopt_optimizer("bobyqa", s), std::invalid_argument);
  s.parameters = {{"initial_step", 0.1}};
  EXPECT_NO_THROW(make_nlopt_optimizer("bobyqa", s));

  OptimizerSettings bad = box(2, -1.0, 1.0, 10);
  bad.upper[1] = -1.0;
  EXPECT_THROW(make_nlopt_optimizer("bobyqa", bad), std::invalid_argument);
  bad = box(2, -1.0, 1.0, 10);
  bad.start = {0.0, 2.0};
  EXPECT_THROW(make_nlopt_optimizer("bobyqa", bad), std::invalid_argument);
  bad.start = {0.0};
  EXPECT_THROW(make_nlopt_optimizer("bobyqa", bad), std::invalid_argument);
}

}  // namespace
}  // namespace imp::learn
