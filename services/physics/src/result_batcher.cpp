#include "imp/physics/result_batcher.hpp"

namespace imp::physics {

ResultGroup ResultBatcher::group_of(const Key& key, std::vector<WorkResult> results) {
  ResultGroup g;
  g.learner_id = std::get<1>(key);
  g.incarnation = std::get<2>(key);
  g.batch = std::get<3>(key);
  g.results = std::move(results);
  return g;
}

void ResultBatcher::expect(const std::string& source, const std::string& learner_id,
                           std::uint64_t incarnation, std::uint64_t batch, std::size_t answers,
                           bool whole) {
  if (answers == 0) return;
  std::lock_guard<std::mutex> lock(mutex_);
  Open& o = open_[Key{source, learner_id, incarnation, batch}];
  o.outstanding += answers;
  o.whole = whole;
}

std::vector<ResultGroup> ResultBatcher::add(WorkResult result, bool running_dry,
                                            Clock::time_point now) {
  std::vector<ResultGroup> out;
  Key key{result.source, result.learner_id, result.incarnation, result.batch};
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = open_.find(key);
  if (it == open_.end()) {
    std::vector<WorkResult> one;
    one.push_back(std::move(result));
    out.push_back(group_of(key, std::move(one)));
  } else {
    Open& o = it->second;
    if (o.held.empty()) o.oldest = now;
    o.held.push_back(std::move(result));
    if (o.outstanding > 0) --o.outstanding;
    if (o.outstanding == 0) {
      out.push_back(group_of(key, std::move(o.held)));
      open_.erase(it);
      holding_.erase(key);
    } else {
      holding_.insert(key);
    }
  }
  if (running_dry) {
    for (auto k = holding_.begin(); k != holding_.end();) {
      Open& o = open_.at(*k);
      if (o.whole) {
        ++k;
        continue;
      }
      out.push_back(group_of(*k, std::move(o.held)));
      o.held.clear();
      k = holding_.erase(k);
    }
  }
  return out;
}

std::vector<ResultGroup> ResultBatcher::abandon(const WorkItem& item) {
  std::vector<ResultGroup> out;
  const Key key{item.source, item.learner_id, item.incarnation, item.batch};
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = open_.find(key);
  if (it == open_.end()) return out;
  Open& o = it->second;
  if (o.outstanding > 0) --o.outstanding;
  if (o.outstanding == 0) {
    if (!o.held.empty()) out.push_back(group_of(key, std::move(o.held)));
    open_.erase(it);
    holding_.erase(key);
  }
  return out;
}

std::vector<ResultGroup> ResultBatcher::take_stale(Clock::time_point now) {
  std::vector<ResultGroup> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto k = holding_.begin(); k != holding_.end();) {
    Open& o = open_.at(*k);
    if (now - o.oldest < (o.whole ? max_hold_whole_ : max_hold_)) {
      ++k;
      continue;
    }
    out.push_back(group_of(*k, std::move(o.held)));
    o.held.clear();  // the rest of the request follows in a later group
    k = holding_.erase(k);
  }
  return out;
}

std::vector<ResultGroup> ResultBatcher::take_all() {
  std::vector<ResultGroup> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [key, o] : open_) {
    if (!o.held.empty()) out.push_back(group_of(key, std::move(o.held)));
  }
  open_.clear();
  holding_.clear();
  return out;
}

std::vector<ResultGroup> ResultBatcher::forget(const std::string& source,
                                               const std::string& learner_id,
                                               std::uint64_t below_incarnation) {
  std::vector<ResultGroup> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = open_.begin(); it != open_.end();) {
    const Key& key = it->first;
    if (std::get<0>(key) != source || std::get<1>(key) != learner_id ||
        std::get<2>(key) >= below_incarnation) {
      ++it;
      continue;
    }
    if (!it->second.held.empty()) out.push_back(group_of(key, std::move(it->second.held)));
    holding_.erase(key);
    it = open_.erase(it);
  }
  return out;
}

std::vector<ResultGroup> ResultBatcher::forget(const std::string& source) {
  std::vector<ResultGroup> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = open_.lower_bound(Key{source, "", 0, 0});
       it != open_.end() && std::get<0>(it->first) == source;) {
    if (!it->second.held.empty()) out.push_back(group_of(it->first, std::move(it->second.held)));
    holding_.erase(it->first);
    it = open_.erase(it);
  }
  return out;
}

std::size_t ResultBatcher::open_requests() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return open_.size();
}

}  // namespace imp::physics
