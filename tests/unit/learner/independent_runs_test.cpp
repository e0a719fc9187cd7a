// Independent runs at once (parameter "independent_runs"): each run is its own sequential
// algorithm, their commits are reported in one fixed interleaving whatever order values come
// back in, and a saved state with commits held continues exactly.
#include "imp/learner/independent_runs.hpp"
#include "imp/learner/optimizer.hpp"
#include "optimizer_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <stdexcept>

namespace imp::learn {
namespace {

using test::box;

double bumpy(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v - 2.0 * std::cos(3.0 * v);
  return s;
}

OptimizerSettings with_runs(OptimizerSettings s, std::size_t runs) {
  s.parameters["independent_runs"] = runs;
  return s;
}

// One committed evaluation as the learner reports it.
struct Commit {
  std::size_t evaluation;
  std::vector<double> x;
  double value;
  double best;
  bool operator==(const Commit& o) const {
    return evaluation == o.evaluation && x == o.x && value == o.value && best == o.best;
  }
};

// Drives an optimizer with up to `depth` candidates out, telling a random one of them each
// time (depth 1: the sequential run). Returns the commits in the order they were reported.
std::vector<Commit> drive(Optimizer& opt, std::size_t depth, std::uint32_t shuffle_seed,
                          std::size_t stop_after = 0) {
  std::mt19937 rng(shuffle_seed);
  std::map<std::uint64_t, std::vector<double>> out;  // asked, not told
  std::map<std::uint64_t, std::pair<std::vector<double>, double>> told;
  std::vector<Commit> commits;
  while (!opt.done() && (stop_after == 0 || commits.size() < stop_after)) {
    while (out.size() < depth) {
      auto c = opt.ask();
      if (!c) break;
      out.emplace(c->id, c->x);
    }
    if (out.empty()) break;
    auto it = out.begin();
    std::advance(it, std::uniform_int_distribution<std::size_t>(0, out.size() - 1)(rng));
    const double v = bumpy(it->second);
    told.emplace(it->first, std::make_pair(it->second, v));
    opt.tell(it->first, v);
    out.erase(it);
    const auto settled = opt.take_resolved();
    for (const Resolution& r : *settled) {
      out.erase(r.id);  // a discarded ask need not be told
      if (!r.committed) continue;
      const auto& [x, value] = told.at(r.id);
      EXPECT_NE(r.evaluation, 0u);
      commits.push_back(Commit{r.evaluation, x, value, r.best});
    }
  }
  return commits;
}

TEST(IndependentRuns, TheCommitsInterleaveTheRunsOwnSequentialRunsInTurn) {
  const OptimizerSettings s = box(3, -5.12, 5.12, 301, 7);
  auto together = make_optimizer("dhc", with_runs(s, 3));
  const std::vector<Commit> commits = drive(*together, 1, 1);
  ASSERT_EQ(commits.size(), 301u);
  // Each run alone, sequentially, with its share of the budget (101, 100, 100) and its seed.
  std::vector<std::vector<std::vector<double>>> alone(3);
  for (std::size_t i = 0; i < 3; ++i) {
    const OptimizerSettings si = independent_run_settings(s, 3, i);
    EXPECT_EQ(si.budget, i == 0 ? 101u : 100u);
    auto one = make_optimizer("dhc", si);
    run_sequential(*one, [&](const std::vector<double>& x) {
      alone[i].push_back(x);
      return bumpy(x);
    });
  }
  EXPECT_EQ(independent_run_settings(s, 3, 0).seed, s.seed);
  EXPECT_NE(independent_run_settings(s, 3, 1).seed, independent_run_settings(s, 3, 2).seed);
  // Turns: run 0, 1, 2, 0, 1, 2, ...; the last one is run 0's 101st.
  double best = 1e300;
  for (std::size_t k = 0; k < commits.size(); ++k) {
    EXPECT_EQ(commits[k].evaluation, k + 1);
    EXPECT_EQ(commits[k].x, alone[k % 3][k / 3]) << "commit " << k + 1;
    best = std::min(best, commits[k].value);
    EXPECT_EQ(commits[k].best, best);
  }
  EXPECT_EQ(together->best_value(), best);
  EXPECT_EQ(together->progress().evaluations, 301u);
}

TEST(IndependentRuns, OutOfOrderValuesGiveTheSequentialCommitsAndBest) {
  const OptimizerSettings s = with_runs(box(4, -5.12, 5.12, 1200, 3), 4);
  auto sequential = make_optimizer("dhc", s);
  const std::vector<Commit> expected = drive(*sequential, 1, 1);
  for (std::uint32_t shuffle : {2u, 3u}) {
    auto parallel = make_optimizer("dhc", s);
    const std::vector<Commit> got = drive(*parallel, 9, shuffle);
    EXPECT_TRUE(got == expected) << "shuffle " << shuffle;
    EXPECT_EQ(parallel->best_x(), sequential->best_x());
    EXPECT_GT(parallel->progress().evaluations_asked, 1300u) << "it speculated";
  }
}

// The wrapper is not DHC's: a population method (CMA-ES, whose tells commit at once) and a
// restarted NLopt method give the same commits in any order of values, and resume exactly.
TEST(IndependentRuns, OtherAlgorithmsInterleaveAndResumeToo) {
  for (const char* algorithm : {"cmaes", "bobyqa"}) {
    const OptimizerSettings s = with_runs(box(3, -5.12, 5.12, 600, 9), 3);
    auto sequential = make_optimizer(algorithm, s);
    const std::vector<Commit> expected = drive(*sequential, 1, 1);
    ASSERT_EQ(expected.size(), 600u) << algorithm;
    auto parallel = make_optimizer(algorithm, s);
    EXPECT_TRUE(drive(*parallel, 8, 4) == expected) << algorithm;
    auto first = make_optimizer(algorithm, s);
    std::vector<Commit> got = drive(*first, 8, 7, 250);
    auto resumed = make_optimizer(algorithm, s);
    resumed->restore(nlohmann::json::parse(first->save().dump()));
    const std::vector<Commit> rest = drive(*resumed, 8, 8);
    got.insert(got.end(), rest.begin(), rest.end());
    EXPECT_TRUE(got == expected) << algorithm << ": resumed";
  }
}

TEST(IndependentRuns, SpeculationChainsStayDistinctAcrossRuns) {
  auto opt = make_optimizer("dhc", with_runs(box(3, -5.12, 5.12, 600, 5), 3));
  std::map<std::uint64_t, double> beat_of_chain;
  std::set<std::uint64_t> ids;
  std::size_t speculative = 0;
  for (int round = 0; round < 20 && !opt->done(); ++round) {
    std::vector<Candidate> asked;
    while (asked.size() < 30) {
      auto c = opt->ask();
      if (!c) break;
      EXPECT_TRUE(ids.insert(c->id).second) << "id " << c->id << " asked twice";
      ASSERT_NE(c->speculation.chain, 0u);
      // A chain belongs to one run: it never carries two different values to beat.
      auto [it, fresh] = beat_of_chain.emplace(c->speculation.chain, c->speculation.beat);
      if (!fresh) {
        ++speculative;
        if (!(std::isnan(it->second) && std::isnan(c->speculation.beat))) {
          EXPECT_EQ(it->second, c->speculation.beat) << "chain " << c->speculation.chain;
        }
      }
      asked.push_back(*c);
    }
    for (const Candidate& c : asked) opt->tell(c.id, bumpy(c.x));
    opt->take_resolved();
  }
  EXPECT_GT(speculative, 20u) << "the runs speculated";
}

TEST(IndependentRuns, ASavedStateWithHeldCommitsContinuesExactly) {
  const OptimizerSettings s = with_runs(box(3, -5.12, 5.12, 900, 11), 3);
  auto whole = make_optimizer("dhc", s);
  const std::vector<Commit> expected = drive(*whole, 1, 1);

  auto first = make_optimizer("dhc", s);
  std::vector<Commit> got = drive(*first, 7, 5, 400);
  const nlohmann::json saved = first->save();
  std::size_t held = 0;
  for (const auto& r : saved.at("runs")) held += r.at("held").size();
  EXPECT_GT(held, 0u) << "the save should fall while some run is ahead of its turn";
  auto resumed = make_optimizer("dhc", s);
  resumed->restore(nlohmann::json::parse(saved.dump()));
  const std::vector<Commit> rest = drive(*resumed, 7, 6);
  got.insert(got.end(), rest.begin(), rest.end());
  EXPECT_TRUE(got == expected);
  EXPECT_EQ(resumed->best_x(), whole->best_x());
  EXPECT_EQ(resumed->best_value(), whole->best_value());
}

TEST(IndependentRuns, BadSettingsAreRefusedNamingTheParameter) {
  const OptimizerSettings s = box(2, -1.0, 1.0, 10, 1);
  const std::vector<nlohmann::json> bads = {0, 65, 2.5, "2", -3};
  for (const nlohmann::json& bad : bads) {
    OptimizerSettings b = s;
    b.parameters["independent_runs"] = bad;
    try {
      make_optimizer("dhc", b);
      ADD_FAILURE() << "accepted " << bad.dump();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("independent_runs"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(make_optimizer("dhc", with_runs(s, 11)), std::invalid_argument);  // > budget
  OptimizerSettings target = with_runs(s, 2);
  target.target = 0.0;
  EXPECT_THROW(make_optimizer("dhc", target), std::invalid_argument);
  // 1 is the plain algorithm, and the others are the algorithm's own errors.
  EXPECT_EQ(make_optimizer("dhc", with_runs(s, 1))->save().value("wrapper", ""), "");
  OptimizerSettings unknown = with_runs(s, 2);
  unknown.parameters["no_such_key"] = 1;
  EXPECT_THROW(make_optimizer("dhc", unknown), std::invalid_argument);
}

TEST(IndependentRuns, ASavedStateOfAnotherShapeIsRefused) {
  const OptimizerSettings s = with_runs(box(2, -1.0, 1.0, 40, 1), 2);
  auto a = make_optimizer("dhc", s);
  drive(*a, 3, 1, 10);
  nlohmann::json saved = a->save();
  auto three = make_optimizer("dhc", with_runs(box(2, -1.0, 1.0, 40, 1), 3));
  EXPECT_THROW(three->restore(saved), std::invalid_argument);
  saved["runs"][0]["reported"] = 1000;
  auto b = make_optimizer("dhc", s);
  EXPECT_THROW(b->restore(saved), std::invalid_argument);
}

}  // namespace
}  // namespace imp::learn
