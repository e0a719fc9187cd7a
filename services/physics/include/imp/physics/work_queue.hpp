#pragma once
// The worker's queue of work items: one queue per learner, served round-robin so that
// learners sharing a worker get equal turns. Items whose scene, policy or trajectory has not
// arrived yet are parked beside the queue (no head-of-line blocking: a learner whose inputs
// are all here is served meanwhile) and answered not_ready after a grace period. Bounded:
// a learner holds at most `max_per_learner` items and at most `max_learners` learners are
// queued at once; a learner's queue is freed when it empties. Thread-safe.

#include "imp/physics/episode_worker.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace imp::physics {

struct WorkQueueLimits {
  std::size_t max_per_learner = 4096;
  std::size_t max_learners = 64;
  std::chrono::milliseconds not_ready_grace{3000};  ///< parked this long, then not_ready
};

class WorkQueue {
 public:
  using Clock = std::chrono::steady_clock;
  explicit WorkQueue(WorkQueueLimits limits = {}) : limits_(limits) {}

  /// False (and the item is not taken) when a limit is reached: the caller answers it.
  bool push(WorkItem item, bool ready, Clock::time_point now = Clock::now());

  /// Moves parked items whose inputs have arrived (`ready` says so) into their queue, and
  /// returns those parked past the grace period (to be answered not_ready).
  std::vector<WorkItem> recheck(const std::function<bool(const WorkItem&)>& ready,
                                Clock::time_point now = Clock::now());

  /// The next item, round-robin over learners; waits up to `wait`. False if none came.
  bool pop(WorkItem& out, std::chrono::milliseconds wait);

  /// Drops every queued and parked item of one learner incarnation (it stopped, or a newer
  /// incarnation of the same learner id appeared). Returns how many were dropped.
  std::size_t drop_learner(const std::string& learner_id, std::uint64_t below_incarnation);

  std::size_t size() const;     ///< queued + parked
  std::size_t learners() const; ///< learners with a queue now
  void wake_all() { cv_.notify_all(); }

 private:
  struct Parked {
    Clock::time_point since;
    WorkItem item;
  };
  WorkQueueLimits limits_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, std::deque<WorkItem>> queues_;
  std::deque<Parked> parked_;
  std::string last_;
  std::size_t queued_ = 0;
};

}  // namespace imp::physics
