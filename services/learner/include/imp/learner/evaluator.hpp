#pragma once
// Evaluators turn candidate weights into objective values. The learning loop keeps an
// evaluator's free slots busy and takes results as they come, so the same loop drives the
// in-process evaluator (one episode at a time, no DDS) and a distributed one (many workers).

#include "imp/learner/experiment.hpp"
#include "imp/learner/speculation.hpp"
#include "imp/physics/episode.hpp"

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

namespace imp::learn {

struct EvaluationResult {
  std::uint64_t id = 0;  ///< the optimizer's candidate id
  std::vector<double> weights;
  double value = 0.0;  ///< objective; NaN when the episode failed
  physics::EpisodeSummary summary;
  /// Not evaluated: a worker skipped it because an earlier candidate of its speculation
  /// chain did better (speculation.hpp). No value; the optimizer is expected to discard it.
  bool moot = false;
};

class Evaluator {
 public:
  virtual ~Evaluator() = default;
  /// How many more candidates it takes now. A submit lowers it by one at most: the learning
  /// loop submits that many before it asks again.
  virtual std::size_t free_slots() const = 0;
  virtual void submit(std::uint64_t id, const std::vector<double>& weights) = 0;
  /// The same for a speculative ask: an evaluator that runs a chain's candidates in order may
  /// answer a moot one without evaluating it (EvaluationResult::moot). By default it is
  /// evaluated like any other.
  virtual void submit_speculative(std::uint64_t id, const std::vector<double>& weights,
                                  const Speculation& /*speculation*/) {
    submit(id, weights);
  }
  /// A finished evaluation, waiting at most `timeout`; nothing if none finished in time.
  virtual std::optional<EvaluationResult> next_result(std::chrono::milliseconds timeout) = 0;
  /// The optimizer's Optimizer::generation_size(), told before each round of asks.
  virtual void set_generation(std::size_t /*candidates*/) {}
};

/// Runs each episode in the calling thread when it is submitted (the embedded default).
class InProcessEvaluator final : public Evaluator {
 public:
  explicit InProcessEvaluator(ExperimentSetup& setup) : setup_(setup) {}
  std::size_t free_slots() const override { return done_.empty() ? 1 : 0; }
  void submit(std::uint64_t id, const std::vector<double>& weights) override;
  std::optional<EvaluationResult> next_result(std::chrono::milliseconds timeout) override;

 private:
  ExperimentSetup& setup_;
  std::deque<EvaluationResult> done_;
};

}  // namespace imp::learn
