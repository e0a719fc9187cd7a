#include "imp/physics/speculation_chains.hpp"

#include "imp/policy/goal.hpp"

namespace imp::physics {

std::string SpeculationChains::key(const WorkItem& i) {
  // A chain number is unique within one learner run: the source, learner id and incarnation
  // scope it (another participant naming the same learner cannot make its items moot).
  return i.source + '/' + i.learner_id + '/' + std::to_string(i.incarnation) + '/' +
         std::to_string(i.chain);
}

bool SpeculationChains::moot(const WorkItem& item) const {
  if (!became_moot(item)) return false;
  count_stopped();
  return true;
}

bool SpeculationChains::became_moot(const WorkItem& item) const {
  if (item.chain == 0) return false;
  const std::string k = key(item);
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = winners_.find(k);
  return it != winners_.end() && it->second < item.candidate;
}

void SpeculationChains::count_stopped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ++skipped_;
}

void SpeculationChains::finished(const WorkItem& item, const WorkResult& r) {
  // NaN never compares better, so a chain without a value to beat never makes anything moot.
  if (item.chain == 0 || r.status != WorkStatus::ok ||
      !policy::does_better(r.value, item.chain_beat, item.chain_maximize)) {
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  record(key(item), item.candidate);
}

void SpeculationChains::notice(const WorkItem& scope, std::uint64_t chain, std::uint64_t candidate) {
  if (chain == 0) return;
  WorkItem at = scope;
  at.chain = chain;
  std::lock_guard<std::mutex> lock(mutex_);
  record(key(at), candidate);
}

void SpeculationChains::record(const std::string& k, std::uint64_t candidate) {
  auto [it, first] = winners_.try_emplace(k, candidate);
  if (!first) {
    if (candidate < it->second) it->second = candidate;
    return;
  }
  order_.push_back(k);
  while (order_.size() > capacity_) {
    winners_.erase(order_.front());
    order_.pop_front();
  }
}

std::uint64_t SpeculationChains::skipped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return skipped_;
}

WorkResult moot_answer(const WorkItem& item) {
  WorkResult r = answer_to(item);
  r.status = WorkStatus::moot;
  r.message = "moot: an earlier candidate of its speculation chain did better";
  r.summary.status = EpisodeStatus::invalid_input;
  r.summary.reason = r.message;
  return r;
}

}  // namespace imp::physics
