#include "imp/learner/evaluator.hpp"

namespace imp::learn {

void InProcessEvaluator::submit(std::uint64_t id, const std::vector<double>& weights) {
  PolicyEvaluation e = setup_.evaluate(weights, false);
  done_.push_back({id, weights, e.value, std::move(e.episode.summary)});
}

std::optional<EvaluationResult> InProcessEvaluator::next_result(std::chrono::milliseconds) {
  if (done_.empty()) return std::nullopt;
  EvaluationResult r = std::move(done_.front());
  done_.pop_front();
  return r;
}

}  // namespace imp::learn
