#pragma once
// The worker's queue of work items, shared fairly in two levels: round-robin over SOURCES
// (the participant that wrote the request, WorkItem::source), then round-robin over the
// learners of that source. A learner id is any string a sender chooses, so sharing by learner
// alone let one participant spoofing 50 learner ids take 50 turns for each real learner's one;
// a participant is a DDS participant, which costs the sender far more than an id (and under
// DDS-Security needs a certificate). Items whose scene, policy or trajectory has not arrived
// yet are parked beside the queue (no head-of-line blocking: a learner whose inputs are all
// here is served meanwhile) and answered not_ready after a grace period. Bounded: a learner
// holds at most `max_per_learner` items, a source at most `max_per_source` items and
// `max_learners` learners, at most `max_sources` sources are queued at once and at most
// `max_items` items in all; a learner's and a source's queues are freed when they empty.
// When the whole queue is full, a source holding less than the largest one still gets in: the
// largest source's newest item makes room (evicted), so that a few flooding participants
// together cannot shut a newcomer out. Thread-safe.

#include "imp/physics/episode_worker.hpp"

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
  std::size_t max_learners = 64;  ///< per source
  std::chrono::milliseconds not_ready_grace{3000};  ///< parked this long, then not_ready
  std::size_t max_per_source = 8192;  ///< queued + parked items of one source
  std::size_t max_sources = 64;
  /// Queued + parked items in all. With the contract's 10^4 weights per candidate an item
  /// holds at most 80 kB, so memory stays bounded whatever the senders do.
  std::size_t max_items = 65536;
};

class WorkQueue {
 public:
  using Clock = std::chrono::steady_clock;
  explicit WorkQueue(WorkQueueLimits limits = {}) : limits_(limits) {}

  /// False (and the item is not taken) when a limit is reached: the caller answers it. An item
  /// evicted to make room (see above) goes to `evicted` when given (else it is dropped).
  bool push(WorkItem item, bool ready, Clock::time_point now = Clock::now(),
            std::vector<WorkItem>* evicted = nullptr);

  /// Whether `n` more items of `learner_id` from `source` would be taken now (what push()
  /// checks, for a whole request at once).
  bool admits(const std::string& source, const std::string& learner_id, std::size_t n) const;

  /// Moves parked items whose inputs have arrived (`ready` says so) into their queue, and
  /// returns those parked past the grace period (to be answered not_ready).
  std::vector<WorkItem> recheck(const std::function<bool(const WorkItem&)>& ready,
                                Clock::time_point now = Clock::now());

  /// The next item, round-robin over sources, then over the learners of the source; waits up
  /// to `wait`. False if none came.
  bool pop(WorkItem& out, std::chrono::milliseconds wait);

  /// Drops every queued and parked item of `learner_id` from `source` whose incarnation is
  /// older than `below_incarnation` (a newer incarnation of the same learner appeared). Only
  /// that source's: another participant naming the same learner id cannot drop its items.
  /// Returns how many were dropped.
  std::size_t drop_learner(const std::string& source, const std::string& learner_id,
                           std::uint64_t below_incarnation);

  /// Drops every queued and parked item of each source that `present` says has left (its
  /// participant is gone: nobody would read the results). Returns the sources dropped.
  std::vector<std::string> drop_absent(const std::function<bool(const std::string&)>& present);

  std::size_t size() const;     ///< queued + parked
  std::size_t learners() const; ///< learners holding a queued or parked item, all sources
  std::size_t sources() const;  ///< sources with a queued or parked item now
  void wake_all() { cv_.notify_all(); }

 private:
  struct Parked {
    Clock::time_point since;
    WorkItem item;
  };
  struct Source {
    std::map<std::string, std::deque<WorkItem>> queues;  ///< by learner id; none empty
    std::map<std::string, std::size_t> held_by;          ///< queued + parked, by learner id
    std::size_t held = 0;                                ///< queued + parked in all
    std::string last;                                    ///< the learner served last
  };
  // Both with mutex_ held. enqueue: into its learner's queue (already counted as held);
  // release: `n` items of that learner left the queue, freeing what holds nothing.
  void enqueue(WorkItem item);
  void release(const std::string& source, const std::string& learner, std::size_t n = 1);
  // With mutex_ held: the source holding the most items other than `except` ("" if none).
  std::string largest_source(const std::string& except) const;
  // With mutex_ held: removes the newest item of `source` (queued, else parked).
  bool evict_newest(const std::string& source, std::vector<WorkItem>* evicted);

  WorkQueueLimits limits_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, Source> sources_;  ///< freed when it holds nothing
  std::deque<Parked> parked_;
  std::string last_source_;
  std::size_t queued_ = 0;
};

}  // namespace imp::physics
