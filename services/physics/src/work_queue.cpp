#include "imp/physics/work_queue.hpp"

#include <algorithm>

namespace imp::physics {

bool WorkQueue::push(WorkItem item, bool ready, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto parked_of = [&](const std::string& learner) {
    return static_cast<std::size_t>(std::count_if(
        parked_.begin(), parked_.end(), [&](const Parked& p) { return p.item.learner_id == learner; }));
  };
  auto q = queues_.find(item.learner_id);
  const std::size_t held = (q == queues_.end() ? 0 : q->second.size()) + parked_of(item.learner_id);
  if (held >= limits_.max_per_learner) return false;
  if (q == queues_.end() && queues_.size() >= limits_.max_learners) return false;
  if (!ready) {
    parked_.push_back({now, std::move(item)});
    return true;
  }
  queues_[item.learner_id].push_back(std::move(item));
  ++queued_;
  cv_.notify_one();
  return true;
}

std::vector<WorkItem> WorkQueue::recheck(const std::function<bool(const WorkItem&)>& ready,
                                         Clock::time_point now) {
  std::vector<WorkItem> expired;
  std::lock_guard<std::mutex> lock(mutex_);
  std::deque<Parked> still;
  for (Parked& p : parked_) {
    if (ready(p.item)) {
      queues_[p.item.learner_id].push_back(std::move(p.item));
      ++queued_;
      cv_.notify_one();
    } else if (now - p.since >= limits_.not_ready_grace) {
      expired.push_back(std::move(p.item));
    } else {
      still.push_back(std::move(p));
    }
  }
  parked_.swap(still);
  return expired;
}

bool WorkQueue::pop(WorkItem& out, std::chrono::milliseconds wait) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, wait, [&] { return queued_ > 0; })) return false;
  auto it = queues_.upper_bound(last_);
  if (it == queues_.end()) it = queues_.begin();
  while (it->second.empty()) {  // empty queues are erased below, but be safe
    if (++it == queues_.end()) it = queues_.begin();
  }
  out = std::move(it->second.front());
  it->second.pop_front();
  last_ = it->first;
  if (it->second.empty()) queues_.erase(it);  // freed: a learner that left costs nothing
  --queued_;
  return true;
}

std::size_t WorkQueue::drop_learner(const std::string& learner_id, std::uint64_t below_incarnation) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t dropped = 0;
  auto q = queues_.find(learner_id);
  if (q != queues_.end()) {
    auto& d = q->second;
    const auto before = d.size();
    d.erase(std::remove_if(d.begin(), d.end(),
                           [&](const WorkItem& i) { return i.incarnation < below_incarnation; }),
            d.end());
    dropped += before - d.size();
    queued_ -= before - d.size();
    if (d.empty()) queues_.erase(q);
  }
  const auto before = parked_.size();
  parked_.erase(std::remove_if(parked_.begin(), parked_.end(),
                               [&](const Parked& p) {
                                 return p.item.learner_id == learner_id &&
                                        p.item.incarnation < below_incarnation;
                               }),
                parked_.end());
  dropped += before - parked_.size();
  return dropped;
}

std::size_t WorkQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queued_ + parked_.size();
}

std::size_t WorkQueue::learners() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queues_.size();
}

}  // namespace imp::physics
