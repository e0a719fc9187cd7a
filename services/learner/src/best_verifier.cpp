#include "imp/learner/best_verifier.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace imp::learn {
namespace {

// Bit for bit: workers of one build give identical doubles; any other difference is a lie.
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::string number(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

}  // namespace

bool BestVerifier::better(double a, double b) const {
  return goal_ == policy::Goal::maximize ? a > b : a < b;
}

bool BestVerifier::beats_best(double value) const { return !best_known_ || better(value, best_); }

void BestVerifier::accept(double value) {
  if (std::isfinite(value) && beats_best(value)) {
    best_known_ = true;
    best_ = value;
  }
}

BestVerifier::Check BestVerifier::next_check(std::uint64_t candidate, Held& h) {
  h.checking = true;
  Check c;
  c.id = next_check_id_++;
  c.weights = h.result.weights;
  for (const Opinion& o : h.opinions) c.avoid.insert(o.worker);
  checks_[c.id] = candidate;
  ++counters_.checks;
  return c;
}

BestVerifier::Step BestVerifier::on_result(const std::string& worker, EvaluationResult result,
                                           bool ok, const CanCheck& can_check) {
  Step step;
  if (!is_check(result.id)) {
    if (!enabled_ || !ok || !std::isfinite(result.value) || !beats_best(result.value)) {
      step.deliver.push_back(std::move(result));
      return step;
    }
    if (!can_check({worker})) {
      ++counters_.unverified;
      accept(result.value);
      step.deliver.push_back(std::move(result));
      return step;
    }
    const std::uint64_t id = result.id;
    Held h;
    h.opinions.push_back(Opinion{worker, result.value, ok, result.summary});
    h.result = std::move(result);
    held_[id] = std::move(h);
    settle_waiting(step);
    return step;
  }

  auto c = checks_.find(result.id);
  if (c == checks_.end()) return step;  // a check's late duplicate
  const std::uint64_t candidate = c->second;
  checks_.erase(c);
  auto it = held_.find(candidate);
  if (it == held_.end()) return step;
  Held& h = it->second;
  h.opinions.push_back(Opinion{worker, result.value, ok, result.summary});
  auto agree = [](const Opinion& a, const Opinion& b) {
    return a.ok && b.ok && same_bits(a.value, b.value);
  };
  const std::vector<Opinion>& o = h.opinions;
  auto settle = [&](EvaluationResult r) {
    accept(r.value);
    step.deliver.push_back(std::move(r));
    held_.erase(it);
    settle_waiting(step);
  };
  if (o.size() == 2 && agree(o[0], o[1])) {
    ++counters_.confirmed;
    settle(std::move(h.result));
    return step;
  }
  if (o.size() == 3) {
    const Opinion* liar = agree(o[0], o[2]) ? &o[1] : agree(o[1], o[2]) ? &o[0] : nullptr;
    if (liar) {
      ++counters_.confirmed;
      ++counters_.distrusted;
      step.distrust.push_back(liar->worker);
      const Opinion& truth = liar == &o[0] ? o[1] : o[0];
      step.log.push_back("worker " + liar->worker + " is no longer trusted: its value " +
                         number(liar->value) + " for candidate " + std::to_string(candidate) +
                         " was not reproduced by " + o[liar == &o[0] ? 1 : 0].worker + " and " +
                         o[2].worker + " (" + number(truth.value) + ")");
      EvaluationResult r = std::move(h.result);
      r.value = truth.value;
      r.summary = truth.summary;
      settle(std::move(r));
      return step;
    }
  }
  // A disagreement always waits for a third worker: one not known yet may still come (it is
  // given back by on_check_abandoned() if none does within the dispatcher's deadline).
  if (o.size() == 2) {
    step.log.push_back("candidate " + std::to_string(candidate) + ": " + o[0].worker + " gave " +
                       number(o[0].value) + ", " + o[1].worker + " gave " + number(o[1].value) +
                       "; asking a third worker");
    step.check = next_check(candidate, h);
    return step;
  }
  // No majority: the candidate counts as a failed evaluation, never as the best.
  ++counters_.not_reproduced;
  std::string why = "not reproduced:";
  for (const Opinion& x : o) why += " " + x.worker + " gave " + (x.ok ? number(x.value) : "an error");
  step.log.push_back("candidate " + std::to_string(candidate) + " " + why);
  EvaluationResult r = std::move(h.result);
  r.value = std::numeric_limits<double>::quiet_NaN();
  r.summary.status = physics::EpisodeStatus::invalid_input;
  r.summary.reason = why;
  step.deliver.push_back(std::move(r));
  held_.erase(it);
  settle_waiting(step);
  return step;
}

BestVerifier::Step BestVerifier::on_check_abandoned(std::uint64_t check_id) {
  Step step;
  auto c = checks_.find(check_id);
  if (c == checks_.end()) return step;
  const std::uint64_t candidate = c->second;
  checks_.erase(c);
  auto it = held_.find(candidate);
  if (it == held_.end()) return step;
  EvaluationResult r = std::move(it->second.result);
  if (it->second.opinions.size() == 1) {
    ++counters_.unverified;
    step.log.push_back("candidate " + std::to_string(candidate) +
                       ": no other worker left to reproduce it; committed unverified");
    accept(r.value);
  } else {
    ++counters_.not_reproduced;
    r.value = std::numeric_limits<double>::quiet_NaN();
    r.summary.status = physics::EpisodeStatus::invalid_input;
    r.summary.reason = "not reproduced: two workers disagreed and no third was left";
    step.log.push_back("candidate " + std::to_string(candidate) + " " + r.summary.reason);
  }
  step.deliver.push_back(std::move(r));
  held_.erase(it);
  settle_waiting(step);
  return step;
}

void BestVerifier::settle_waiting(Step& step) {
  // Every result waiting here beat the verified best when it came; those that no longer do
  // (a better one was confirmed since) can never become the best. Of the others, the best
  // needs a check unless one under way is at least as good (if that one is confirmed, these
  // are no longer bests; if not, this runs again). Ties: lowest id.
  const Held* best_checking = nullptr;
  auto next = held_.end();
  for (auto it = held_.begin(); it != held_.end();) {
    Held& h = it->second;
    if (h.checking) {
      if (!best_checking || better(h.result.value, best_checking->result.value)) best_checking = &h;
    } else if (!beats_best(h.result.value)) {
      step.deliver.push_back(std::move(h.result));
      it = held_.erase(it);
      continue;
    } else if (next == held_.end() || better(h.result.value, next->second.result.value)) {
      next = it;
    }
    ++it;
  }
  if (next == held_.end() || step.check) return;
  if (best_checking && !better(next->second.result.value, best_checking->result.value)) return;
  step.check = next_check(next->first, next->second);
}

}  // namespace imp::learn
