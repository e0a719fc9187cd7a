// CMA-ES: optimum, bounds, budget, population asks (several workers), out-of-order tells,
// restarts, bit-exact save/restore.
#include "imp/learner/cmaes.hpp"
#include "optimizer_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace imp::learn {
namespace {

using test::box;

double sphere(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return s;
}

// Many local optima: IPOP restarts double lambda.
double rastrigin(const std::vector<double>& x) {
  double s = 10.0 * static_cast<double>(x.size());
  for (double v : x) s += v * v - 10.0 * std::cos(2.0 * M_PI * v);
  return s;
}

double rosenbrock(const std::vector<double>& x) {
  return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
}

// Every evaluation of a run, in the order they were committed (the values told).
struct Trace {
  std::vector<std::vector<double>> points;
  std::vector<double> values;
  bool operator==(const Trace& o) const { return points == o.points && values == o.values; }
};

Trace run_traced(Optimizer& opt, const std::function<double(const std::vector<double>&)>& f) {
  Trace t;
  while (!opt.done()) {
    const auto c = opt.ask();
    if (!c) break;
    const double v = f(c->x);
    t.points.push_back(c->x);
    t.values.push_back(v);
    opt.tell(c->id, v);
  }
  return t;
}

TEST(Cmaes, ReachesTheSphereAndRosenbrockOptima) {
  auto s10 = make_cmaes(box(10, -5.12, 5.12, 5000));
  run_sequential(*s10, sphere);
  EXPECT_LT(s10->best_value(), 1e-10);
  auto rb = make_cmaes(box(2, -2.048, 2.048, 5000));
  run_sequential(*rb, rosenbrock);
  EXPECT_LT(rb->best_value(), 1e-10);
}

TEST(Cmaes, StaysInTheBoxStopsAtBudgetAndTargetAndMaximises) {
  // Optimum at the lower corner: samples keep falling outside and are projected.
  OptimizerSettings s = box(4, -0.3, 2.0, 777);
  auto opt = make_cmaes(s);
  std::size_t calls = 0;
  run_sequential(*opt, [&](const std::vector<double>& x) {
    ++calls;
    for (double v : x) EXPECT_TRUE(v >= -0.3 && v <= 2.0);
    return sphere({x[0] + 1.0, x[1] + 1.0, x[2] + 1.0, x[3] + 1.0});
  });
  EXPECT_EQ(calls, 777u);
  for (double v : opt->best_x()) EXPECT_NEAR(v, -0.3, 1e-6);

  OptimizerSettings t = box(3, -5.12, 5.12, 100000);
  t.target = 1e-4;
  auto tgt = make_cmaes(t);
  run_sequential(*tgt, sphere);
  EXPECT_LE(tgt->best_value(), 1e-4);
  EXPECT_LT(tgt->progress().evaluations, 2000u);

  OptimizerSettings m = box(2, -1.0, 1.0, 2000);
  m.goal = Goal::maximize;
  auto mx = make_cmaes(m);
  run_sequential(*mx, [](const std::vector<double>& x) { return 5.0 - sphere(x); });
  EXPECT_NEAR(mx->best_value(), 5.0, 1e-9);
}

TEST(Cmaes, AsksAWholeGenerationAtOnceAndAcceptsTellsInAnyOrder) {
  const std::size_t n = 6;  // lambda = 4 + floor(3 ln 6) = 9
  auto sequential = make_cmaes(box(n, -3, 3, 900, 5));
  const Trace seq = run_traced(*sequential, sphere);

  auto parallel = make_cmaes(box(n, -3, 3, 900, 5));
  std::vector<std::pair<std::uint64_t, std::vector<double>>> batch;
  std::vector<std::vector<double>> asked;
  std::size_t widest = 0;
  while (!parallel->done()) {
    while (auto c = parallel->ask()) {
      batch.push_back({c->id, c->x});
      asked.push_back(c->x);
    }
    ASSERT_FALSE(batch.empty());
    widest = std::max(widest, batch.size());
    std::reverse(batch.begin(), batch.end());  // tell last-asked first
    for (const auto& [id, x] : batch) parallel->tell(id, sphere(x));
    batch.clear();
  }
  EXPECT_EQ(widest, 9u);  // one generation: nine workers busy
  EXPECT_EQ(asked, seq.points);
  EXPECT_EQ(parallel->best_value(), sequential->best_value());
  EXPECT_EQ(parallel->best_x(), sequential->best_x());
}

TEST(Cmaes, RestartsWithALargerPopulationWhenTheStepCollapses) {
  // Rastrigin: IPOP restarts double lambda.
  OptimizerSettings s = box(3, -5.12, 5.12, 20000, 2);
  s.parameters = {{"tol_x", 1e-8}};
  auto opt = make_cmaes(s);
  run_sequential(*opt, rastrigin);
  EXPECT_GE(opt->progress().restarts, 1u);
  EXPECT_GT(opt->save().at("lambda").get<std::size_t>(), 7u);  // 4 + floor(3 ln 3) = 7 at first
}

TEST(Cmaes, RestoredMidGenerationContinuesBitIdentically) {
  const auto f = rosenbrock;
  auto whole = make_cmaes(box(2, -2.048, 2.048, 600, 9));
  const Trace full = run_traced(*whole, f);

  // Stop after 134 evaluations (lambda 6: 22 generations and two samples) with two candidates of the generation still in flight, save,
  // restore into a fresh optimizer (through the JSON text, as a checkpoint file would), go on.
  auto first = make_cmaes(box(2, -2.048, 2.048, 600, 9));
  Trace resumed;
  while (resumed.values.size() < 134) {
    const auto c = first->ask();
    ASSERT_TRUE(c);
    resumed.points.push_back(c->x);
    resumed.values.push_back(f(c->x));
    first->tell(c->id, resumed.values.back());
  }
  const auto lost1 = first->ask();
  const auto lost2 = first->ask();
  ASSERT_TRUE(lost1 && lost2);
  const std::string text = first->save().dump();
  auto second = make_cmaes(box(2, -2.048, 2.048, 600, 9));
  second->restore(nlohmann::json::parse(text));
  const auto again = second->ask();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->x, lost1->x);  // the in-flight candidates are asked again
  second->tell(again->id, f(again->x));
  resumed.points.push_back(again->x);
  resumed.values.push_back(f(again->x));
  const Trace rest = run_traced(*second, f);
  resumed.points.insert(resumed.points.end(), rest.points.begin(), rest.points.end());
  resumed.values.insert(resumed.values.end(), rest.values.begin(), rest.values.end());
  EXPECT_TRUE(resumed == full);
  const double a = second->best_value(), b = whole->best_value();
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
  // The whole state agrees too, except the count of asks (the two re-asked candidates).
  nlohmann::json saved_second = second->save(), saved_whole = whole->save();
  EXPECT_EQ(saved_second.at("asked").get<std::size_t>(), saved_whole.at("asked").get<std::size_t>() + 2);
  saved_second.erase("asked");
  saved_whole.erase("asked");
  EXPECT_EQ(saved_second, saved_whole);
}

// Saved right after each IPOP restart, where B and D were set to the identity rather than
// decomposed from C (restore() decomposes C again, and the samples are drawn again with
// them): each such state resumes to the same run.
TEST(Cmaes, ResumesBitIdenticallyFromAStateSavedJustAfterARestart) {
  OptimizerSettings s = box(3, -5.12, 5.12, 4000, 2);
  s.parameters = {{"tol_x", 1e-8}};
  auto whole = make_cmaes(s);
  const Trace full = run_traced(*whole, rastrigin);
  auto opt = make_cmaes(s);
  std::size_t restarts = 0, checked = 0;
  for (std::size_t done = 0; !opt->done(); ++done) {
    if (opt->progress().restarts != restarts) {
      restarts = opt->progress().restarts;
      auto resumed = make_cmaes(s);
      resumed->restore(nlohmann::json::parse(opt->save().dump()));
      const Trace rest = run_traced(*resumed, rastrigin);
      ASSERT_EQ(rest.points.size(), full.points.size() - done) << "after restart " << restarts;
      EXPECT_TRUE(std::equal(rest.points.begin(), rest.points.end(), full.points.begin() + static_cast<std::ptrdiff_t>(done)))
          << "after restart " << restarts;
      ++checked;
    }
    const auto c = opt->ask();
    ASSERT_TRUE(c);
    opt->tell(c->id, rastrigin(c->x));
  }
  EXPECT_GE(checked, 1u);
}

// A state holds no samples: they are drawn again from the random state the generation began
// with. A state whose generation_rng does not lead to its rng is refused.
TEST(Cmaes, SavesNoSamplesAndRefusesAGenerationRngThatDoesNotLeadToItsRng) {
  auto opt = make_cmaes(box(2, -2.048, 2.048, 600, 9));
  for (int i = 0; i < 20; ++i) {
    const auto c = opt->ask();
    ASSERT_TRUE(c);
    opt->tell(c->id, rosenbrock(c->x));
  }
  const nlohmann::json state = opt->save();
  EXPECT_FALSE(state.contains("samples"));
  ASSERT_TRUE(state.contains("generation_rng"));
  auto again = make_cmaes(box(2, -2.048, 2.048, 600, 9));
  EXPECT_NO_THROW(again->restore(state));
  nlohmann::json tampered = state;
  tampered["generation_rng"][0] = tampered["generation_rng"][0].get<std::uint64_t>() ^ 1u;
  auto refused = make_cmaes(box(2, -2.048, 2.048, 600, 9));
  try {
    refused->restore(tampered);
    ADD_FAILURE() << "a generation_rng that does not lead to rng was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("generation_rng"), std::string::npos) << e.what();
  }
  nlohmann::json short_costs = state;
  short_costs["sample_costs"].erase(0);
  EXPECT_THROW(make_cmaes(box(2, -2.048, 2.048, 600, 9))->restore(short_costs), std::invalid_argument);
  // A short row of the covariance (found by mutating checkpoints) was read past its end by
  // at(): std::out_of_range, which the resume did not take for a bad file (exit 1, no field).
  nlohmann::json short_row = state;
  short_row["cov"][1].erase(0);
  try {
    make_cmaes(box(2, -2.048, 2.048, 600, 9))->restore(short_row);
    ADD_FAILURE() << "a covariance row of the wrong size was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cov row 1 has 1 numbers, expected 2"), std::string::npos)
        << e.what();
  }
}

// A checkpoint written before the samples were drawn again (it holds them: the asset was
// saved by that code at 134 evaluations, lambda 6, two candidates in flight) resumes bit for
// bit; until its generation ends, its samples go on being saved.
TEST(Cmaes, RestoresAStateThatHoldsItsSamplesBitIdentically) {
  const auto f = rosenbrock;
  auto whole = make_cmaes(box(2, -2.048, 2.048, 600, 9));
  const Trace full = run_traced(*whole, f);
  std::ifstream in(std::string(IMP_TEST_ASSETS) + "/checkpoints/cmaes-state-with-samples.json");
  ASSERT_TRUE(in) << "missing asset";
  const nlohmann::json old_state = nlohmann::json::parse(in);
  ASSERT_TRUE(old_state.contains("samples"));
  auto resumed = make_cmaes(box(2, -2.048, 2.048, 600, 9));
  resumed->restore(old_state);
  // Mid-generation, saved again: still with its samples, and that restores too.
  const nlohmann::json mid = resumed->save();
  EXPECT_TRUE(mid.contains("samples"));
  EXPECT_FALSE(mid.contains("generation_rng"));
  auto resumed_twice = make_cmaes(box(2, -2.048, 2.048, 600, 9));
  resumed_twice->restore(nlohmann::json::parse(mid.dump()));
  const Trace rest = run_traced(*resumed_twice, f);
  ASSERT_EQ(rest.points.size(), full.points.size() - 134);
  EXPECT_TRUE(std::equal(rest.points.begin(), rest.points.end(), full.points.begin() + 134));
  const double a = resumed_twice->best_value(), b = whole->best_value();
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
  // A later generation's state holds no samples again.
  EXPECT_FALSE(resumed_twice->save().contains("samples"));
}

TEST(Cmaes, RejectsBadSettingsAndForeignStates) {
  EXPECT_THROW(make_cmaes(box(0, 0, 1, 10)), std::invalid_argument);
  EXPECT_THROW(make_cmaes(box(2, 1, 0, 10)), std::invalid_argument);
  OptimizerSettings s = box(2, 0, 1, 10);
  s.parameters = {{"populaton", 4}};
  EXPECT_THROW(make_cmaes(s), std::invalid_argument);
  s.parameters = {{"restart", "sometimes"}};
  EXPECT_THROW(make_cmaes(s), std::invalid_argument);
  auto opt = make_cmaes(box(2, 0, 1, 10));
  EXPECT_THROW(opt->restore({{"algorithm", "dhc"}}), std::invalid_argument);
  EXPECT_THROW(opt->tell(12345, 1.0), std::invalid_argument);
  // A non-finite value is the worst value, not a crash.
  auto nan = make_cmaes(box(2, -1, 1, 200));
  run_sequential(*nan, [](const std::vector<double>& x) { return x[0] > 0 ? NAN : sphere(x); });
  EXPECT_LE(nan->best_x()[0], 0.0);
}

}  // namespace
}  // namespace imp::learn
