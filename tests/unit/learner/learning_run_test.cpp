// The learning loop with a speculative optimizer and out-of-order results (what several DDS
// workers produce): evaluations.csv marks which rows the optimizer committed, the committed
// rows are exactly the budget, and best.json/summary.json hold the optimizer's best even when
// it is committed while another result is handled.
#include "imp/learner/learning_run.hpp"
#include "imp/learner/experiment.hpp"
#include "imp/policy/goal.hpp"
#include "imp_test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <set>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace imp::learn {
namespace {

// Holds `slots` candidates and answers them newest first: a speculative DHC commits an
// earlier candidate only when its value arrives, after later ones were told.
class ReversingEvaluator final : public Evaluator {
 public:
  ReversingEvaluator(ExperimentSetup& setup, std::size_t slots) : setup_(setup), slots_(slots) {}
  std::size_t free_slots() const override {
    return held_.size() < slots_ ? slots_ - held_.size() : 0;
  }
  void submit(std::uint64_t id, const std::vector<double>& weights) override {
    held_.push_back({id, weights});
  }
  std::optional<EvaluationResult> next_result(std::chrono::milliseconds) override {
    if (held_.empty()) return std::nullopt;
    auto [id, w] = held_.back();
    held_.pop_back();
    const PolicyEvaluation e = setup_.evaluate(w);
    EvaluationResult r;
    r.id = id;
    r.weights = w;
    r.value = e.value;
    r.summary = e.episode.summary;
    return r;
  }

 private:
  ExperimentSetup& setup_;
  std::size_t slots_;
  std::deque<std::pair<std::uint64_t, std::vector<double>>> held_;
};

// A worker of `slots` places that runs candidates in the order they came and, as imp-physics
// does (physics/speculation_chains.hpp), answers a speculative one moot once an earlier one of
// its chain did better than the chain's value. `liar`: it also calls the second and later
// candidates of every chain moot with no winner (a worker that lies, or a verification that
// overturned the winner): the learning loop must then send them again.
class ChainingEvaluator final : public Evaluator {
 public:
  ChainingEvaluator(ExperimentSetup& setup, std::size_t slots, bool liar = false)
      : setup_(setup), slots_(slots), liar_(liar) {}
  std::size_t free_slots() const override {
    return held_.size() < slots_ ? slots_ - held_.size() : 0;
  }
  void submit(std::uint64_t id, const std::vector<double>& weights) override {
    held_.push_back({id, weights, Speculation{}});
  }
  void submit_speculative(std::uint64_t id, const std::vector<double>& weights,
                          const Speculation& s) override {
    held_.push_back({id, weights, s});
  }
  std::optional<EvaluationResult> next_result(std::chrono::milliseconds) override {
    if (held_.empty()) return std::nullopt;
    Held h = held_.front();
    held_.pop_front();
    EvaluationResult r;
    r.id = h.id;
    r.weights = h.weights;
    const auto winner = winners_.find(h.spec.chain);
    const bool moot = h.spec.chain != 0 && ((winner != winners_.end() && winner->second < h.id) ||
                                            (liar_ && !firsts_.emplace(h.spec.chain).second));
    if (moot) {
      ++moot_;
      r.moot = true;
      r.value = std::numeric_limits<double>::quiet_NaN();
      return r;
    }
    const PolicyEvaluation e = setup_.evaluate(h.weights);
    r.value = e.value;
    r.summary = e.episode.summary;
    if (h.spec.chain != 0 && policy::does_better(r.value, h.spec.beat, h.spec.maximize)) {
      winners_.emplace(h.spec.chain, h.id);
    }
    ++evaluated_;
    return r;
  }
  std::size_t moot() const { return moot_; }
  std::size_t evaluated() const { return evaluated_; }

 private:
  struct Held {
    std::uint64_t id;
    std::vector<double> weights;
    Speculation spec;
  };
  ExperimentSetup& setup_;
  std::size_t slots_;
  bool liar_;
  std::deque<Held> held_;
  std::map<std::uint64_t, std::uint64_t> winners_;
  std::set<std::uint64_t> firsts_;
  std::size_t moot_ = 0, evaluated_ = 0;
};

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST(LearningRun, SpeculativeRowsAreMarkedAndTheBestIsTheOptimizers) {
  ExperimentSpec spec = load_experiment(test::asset_path("experiments/tiny-config1.json"));
  spec.budget = 60;
  ExperimentSetup setup(spec);
  const std::string dir = ::testing::TempDir() + "imp_learning_run_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  ReversingEvaluator evaluator(setup, 3);
  LearnOptions options;
  options.run_dir = dir;
  const LearnResult result = learn(setup, evaluator, options);
  EXPECT_EQ(result.evaluations, 60u);

  const auto rows = read_csv(dir + "/evaluations.csv");
  ASSERT_GT(rows.size(), 1u);
  ASSERT_GE(rows[0].size(), 13u);
  EXPECT_EQ(rows[0][12], "committed");
  std::size_t committed = 0, discarded = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    (rows[i][12] == "1" ? committed : discarded) += 1;
  }
  EXPECT_EQ(committed, 60u);
  EXPECT_GT(discarded, 0u) << "three in flight, answered newest first: DHC must discard some";

  std::ifstream s(dir + "/summary.json");
  const nlohmann::json summary = nlohmann::json::parse(s);
  EXPECT_EQ(summary.at("best_value").get<double>(), result.best_value);
  ASSERT_FALSE(summary.at("best").is_null());
  EXPECT_EQ(summary.at("best").at("value").get<double>(), result.best_value);
  EXPECT_EQ(summary.at("best").at("weights").get<std::vector<double>>(), result.best_weights);
}

// The committed rows of a run's evaluations.csv, in order, as the given columns (0:
// evaluation, 2: value, 11: best so far; 12 is "committed").
using Rows = std::vector<std::vector<std::string>>;
Rows committed_rows(const std::string& dir, const std::vector<std::size_t>& columns = {0, 2}) {
  Rows out;
  const auto rows = read_csv(dir + "/evaluations.csv");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].size() <= 12 || rows[i][12] != "1") continue;
    std::vector<std::string> picked;
    for (std::size_t c : columns) picked.push_back(rows[i].at(c));
    out.push_back(std::move(picked));
  }
  return out;
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The embedded (sequential) run that every other evaluator must reproduce, and its committed rows.
struct Reference {
  LearnResult result;
  Rows rows;
  std::string dir;
};
Reference sequential_run(ExperimentSetup& setup, const std::string& name) {
  LearnOptions options;
  options.run_dir = fresh_dir(name);
  InProcessEvaluator sequential(setup);
  Reference r{learn(setup, sequential, options), {}, options.run_dir};
  r.rows = committed_rows(options.run_dir);
  return r;
}

ExperimentSpec tiny_experiment(std::size_t budget) {
  ExperimentSpec spec = load_experiment(test::asset_path("experiments/tiny-config1.json"));
  spec.budget = budget;
  return spec;
}

TEST(LearningRun, MootSpeculationsAreSkippedAndTheRunIsTheSequentialOne) {
  ExperimentSetup setup(tiny_experiment(80));
  const Reference reference_run = sequential_run(setup, "imp_learning_run_sequential");
  const LearnResult& reference = reference_run.result;
  const auto& reference_rows = reference_run.rows;

  ChainingEvaluator chaining(setup, 3);
  LearnOptions options;
  options.run_dir = fresh_dir("imp_learning_run_chaining");
  const LearnResult result = learn(setup, chaining, options);
  EXPECT_GT(chaining.moot(), 0u) << "DHC speculates and succeeds: some asks must become moot";
  EXPECT_EQ(result.evaluations, reference.evaluations);
  EXPECT_EQ(result.best_value, reference.best_value);
  EXPECT_EQ(result.best_weights, reference.best_weights);
  EXPECT_EQ(committed_rows(options.run_dir), reference_rows);
  // A moot candidate ran nothing and has no row: rows are the episodes evaluated.
  EXPECT_EQ(read_csv(options.run_dir + "/evaluations.csv").size() - 1, chaining.evaluated());
}

// Answers in any order (newest first here; a re-sent candidate or a second worker does the
// same) are told in the order their candidates were asked: the committed rows, their
// evaluation numbers and best-so-far column, and the best's evaluation are the embedded run's,
// for a speculative optimizer (DHC) and a population (CMA-ES) alike.
TEST(LearningRun, AnswersInAnyOrderGiveTheSequentialRunsRows) {
  for (const std::string algorithm : {"dhc", "cmaes"}) {
    SCOPED_TRACE(algorithm);
    ExperimentSpec spec = tiny_experiment(70);
    spec.algorithm = algorithm;
    if (algorithm == "cmaes") spec.optimizer_parameters = nlohmann::json::object();
    ExperimentSetup setup(spec);
    const Reference ref = sequential_run(setup, "imp_learning_run_in_order_ref_" + algorithm);

    ReversingEvaluator reversing(setup, 4);
    LearnOptions options;
    options.run_dir = fresh_dir("imp_learning_run_in_order_" + algorithm);
    const LearnResult result = learn(setup, reversing, options);
    EXPECT_EQ(result.best_value, ref.result.best_value);
    EXPECT_EQ(result.best_weights, ref.result.best_weights);
    EXPECT_EQ(committed_rows(options.run_dir, {0, 2, 11}), committed_rows(ref.dir, {0, 2, 11}));
    std::ifstream a(options.run_dir + "/best.json"), b(ref.dir + "/best.json");
    EXPECT_EQ(nlohmann::json::parse(a).at("evaluation"), nlohmann::json::parse(b).at("evaluation"));
  }
}

TEST(LearningRun, AMootAnswerTheOptimizerStillNeedsIsSentAgain) {
  ExperimentSetup setup(tiny_experiment(40));
  const LearnResult reference = sequential_run(setup, "imp_learning_run_sequential_40").result;

  ChainingEvaluator liar(setup, 3, /*liar=*/true);
  LearnOptions options;
  options.run_dir = fresh_dir("imp_learning_run_liar");
  std::vector<std::string> lines;
  options.progress = [&](const std::string& line) { lines.push_back(line); };
  const LearnResult result = learn(setup, liar, options);
  EXPECT_GT(liar.moot(), 0u);
  EXPECT_EQ(result.evaluations, reference.evaluations);
  EXPECT_EQ(result.best_value, reference.best_value);
  EXPECT_TRUE(std::any_of(lines.begin(), lines.end(), [](const std::string& l) {
    return l.find("answered moot were still needed") != std::string::npos;
  }));
}

}  // namespace
}  // namespace imp::learn
