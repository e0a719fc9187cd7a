// The learning loop with a speculative optimizer and out-of-order results (what several DDS
// workers produce): evaluations.csv marks which rows the optimizer committed, the committed
// rows are exactly the budget, and best.json/summary.json hold the optimizer's best even when
// it is committed while another result is handled.
#include "imp/learner/learning_run.hpp"
#include "imp/learner/experiment.hpp"
#include "imp_test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <deque>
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

}  // namespace
}  // namespace imp::learn
