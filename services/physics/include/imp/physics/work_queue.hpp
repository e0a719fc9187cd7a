#pragma once
// The worker's queue of work items, shared in two levels: over SOURCES (the participant that
// wrote the request, WorkItem::source), then round-robin over the learners of that source.
// Sources: on three pops of four the source with the fewest queued items goes first, on the
// fourth the next in round-robin order (its own cursor). And before serving a source with a
// backlog (`heavy_backlog` items or more) on a fewest-first pop, the queue waits up to
// `light_hold` for a light source served within `light_window` that has nothing queued now:
// a sequential learner sends its next request only after its result, a round trip after the
// worker has picked its next item, so without the wait a flood's backlog would run one of its
// episodes for each of the learner's (half the worker). The queue keeps count of how often a
// wait saw a light source come back: while fewer than one in five do (`light_hold_useful`),
// it waits only on one pop in `light_hold_probe_every`. Light sources far away never come back
// within 500 us: with eight DHC learners behind a 40 ms link sharing one worker, the waits
// idled it a fifth of the time (docs/deployment.md, "Several learners on one slow link").
// A flood gets the round-robin turns; a
// population method's long queue too, so next to sequential learners it gets less than an
// equal share (docs/security.md, "Floods"). A source holding more than `over_asking` queued
// items — more than the protocol lets learners hold at a worker — gives its round-robin turns
// to the others (but one in `over_asking_turn_every` of its own) and otherwise runs only when
// no one else has work and no light source was served within `light_window` (a slot stays
// idle rather than run it beside a sequential learner). A learner id is any string a sender chooses, so sharing by learner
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

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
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
  std::size_t heavy_backlog = 8;  ///< queued items that make a source's backlog "heavy"
  /// Queued items past what the protocol lets one learner hold at a worker (slots + ahead: at
  /// most 64 + 255) several times over: such a source asks more than any learner of this
  /// project can use (a flood, or many learners in one process). Its round-robin turns go to
  /// the others but one in `over_asking_turn_every`; it runs in idle slots only when nobody
  /// else has an item queued and no light source was served within light_window
  /// (docs/security.md, "Over-asking sources").
  std::size_t over_asking = 1024;
  std::uint64_t over_asking_turn_every = 16;
  /// In front of an over-asking source the wait for a light source's next item is this long
  /// (longer than light_hold: it costs no legitimate backlog anything).
  std::chrono::microseconds over_asking_hold{2000};
  std::chrono::microseconds light_hold{500};  ///< 0: never wait for a light source
  /// The share of waits that must see a light source come back (a moving average) for the
  /// queue to go on waiting on every pop; below it, it waits on one pop in this many.
  double light_hold_useful = 0.2;
  std::uint64_t light_hold_probe_every = 16;
  std::chrono::milliseconds light_window{2000};
  /// An idle slot polls this long for the next item before it sleeps (0: never). Waking a
  /// sleeping slot thread costs the hand-over from the receive thread ~12-17 us here, most
  /// of what a request's round trip through imp-physics costs beyond a bare Fast DDS echo.
  /// One slot polls at a time; while polls keep finding nothing (fewer than idle_spin_useful
  /// of them found an item, a moving average) only one pop in idle_spin_probe_every polls,
  /// so a worker whose learner is far away or gone does not keep burning its idle time.
  std::chrono::microseconds idle_spin{0};
  double idle_spin_useful = 0.2;
  std::uint64_t idle_spin_probe_every = 16;
};

/// What the idle polls did (WorkQueueLimits::idle_spin).
struct IdleSpinCounts {
  std::uint64_t polls = 0;  ///< polls made
  std::uint64_t found = 0;  ///< polls that an item ended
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

  /// The next item (the source as above, then round-robin over the learners of the source);
  /// waits up to `wait` for one (and up to `light_hold` more for a light source, see above).
  /// False if none came.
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
  IdleSpinCounts idle_spin_counts() const;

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
  // With mutex_ held: the source to serve now (queued_ > 0), as described above.
  std::map<std::string, Source>::iterator pick(bool backlog_turn);
  // With mutex_ held: whether this pop's round-robin turn may go to an over-asking source.
  bool over_askings_turn() const {
    return limits_.over_asking_turn_every > 0 &&
           turns_ % (kRoundRobinEvery * limits_.over_asking_turn_every) == 0;
  }
  // With mutex_ held: whether a light source served within light_window has nothing queued.
  bool light_source_awaited(Clock::time_point now);
  // With mutex_ held: whether such a light source has an item queued again.
  bool light_source_back() const;

  // Polls for an item without the lock (idle_spin), if no other slot is polling and polls
  // pay; pop() then takes the lock and the item as before.
  void poll_for_item();

  std::string last_source_;
  // Written with mutex_ held; read without it only by poll_for_item(), as a hint.
  std::atomic<std::size_t> queued_{0};
  // The polling slot's: only the thread that set polling_ touches the rest.
  std::atomic<bool> polling_{false};
  double idle_spin_success_ = 1.0;  ///< moving average: polls that found an item
  std::uint64_t idle_pops_ = 0;     ///< pops that found the queue empty, while polls did not pay
  std::atomic<std::uint64_t> polls_{0}, polls_found_{0};
  static constexpr std::uint64_t kRoundRobinEvery = 4;
  std::uint64_t turns_ = 0;         ///< pops so far
  std::string round_robin_source_;  ///< the source the last round-robin turn served
  std::map<std::string, Clock::time_point> light_served_;  ///< light sources, when last served
  double light_hold_success_ = 1.0;  ///< moving average: waits that saw a light source back
  static constexpr std::size_t kMaxLight = 64;
};

}  // namespace imp::physics
