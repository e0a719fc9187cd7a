#pragma once
// Which results leave together: the answers to one request travel in one imp/episode/result
// sample, sent when the request's last candidate is answered, or earlier when the worker is
// about to run out of work (the learner must hear in time to refill it). Every sample costs the learner
// (and the worker) a wake-up of a thread, which on a virtualised host is most of the learner's
// CPU per episode; a request's candidates are what the learner can use together anyway (a
// population, or a speculative DHC run). So that a batch of slow (hardware) episodes still
// reports what it has, answers held longer than `max_hold` leave without the rest, which
// follow in a later sample of the same batch. A request the learner asked to be answered whole
// (a population's share, of no use to it in part) is held up to `max_hold_whole`: flushed every
// 20 ms, a share of 48 two-millisecond episodes left in 4-5 samples instead of one.
// No DDS here: imp::physics::WorkerNode writes what this class hands out. Thread-safe (slot
// threads add, the poll thread flushes).

#include "imp/physics/episode_worker.hpp"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace imp::physics {

/// Answers to one request (some or all of them), in the order they were given.
struct ResultGroup {
  std::string learner_id;
  std::uint64_t incarnation = 0;
  std::uint64_t batch = 0;
  std::vector<WorkResult> results;
};

class ResultBatcher {
 public:
  using Clock = std::chrono::steady_clock;
  /// `max_hold_whole` stays well below a learner's deadline for a candidate (3 s by default):
  /// a result held past it would be sent again elsewhere.
  explicit ResultBatcher(std::chrono::milliseconds max_hold = std::chrono::milliseconds(20),
                         std::chrono::milliseconds max_hold_whole = std::chrono::milliseconds(500))
      : max_hold_(max_hold), max_hold_whole_(std::max(max_hold, max_hold_whole)) {}

  /// A request was taken from `source` (the sending participant, WorkItem::source): `answers`
  /// results will be given for it (run, refused or not ready). `whole`: the learner asked for
  /// the request's answers together (EpisodeRequest.answer_whole): they are not flushed when
  /// the worker runs dry, only when complete or stale.
  void expect(const std::string& source, const std::string& learner_id,
              std::uint64_t incarnation, std::uint64_t batch, std::size_t answers,
              bool whole = false);
  /// One answer; returns the groups to send now: its request's, if this answer completes it
  /// (a result for a request that was not expected leaves alone, at once), and, with
  /// `running_dry` (the worker has at most one episode per slot left to run), everything held
  /// but the `whole` requests', so that the learner can refill the worker before it idles.
  std::vector<ResultGroup> add(WorkResult result, bool running_dry = false,
                               Clock::time_point now = Clock::now());
  /// An expected answer that will never be given (its item was evicted from a full queue):
  /// returns the request's held answers if that was the last one outstanding.
  std::vector<ResultGroup> abandon(const WorkItem& item);
  /// Groups whose oldest answer has waited `max_hold` (`max_hold_whole` for a whole request),
  /// to send without the rest.
  std::vector<ResultGroup> take_stale(Clock::time_point now = Clock::now());
  /// Everything held, complete or not (the worker is stopping).
  std::vector<ResultGroup> take_all();
  /// Forgets a source's requests of one learner older than `below_incarnation` (their queued
  /// items were dropped, so they will never complete); returns their held answers.
  std::vector<ResultGroup> forget(const std::string& source, const std::string& learner_id,
                                  std::uint64_t below_incarnation);
  /// Forgets every request of a source (its participant left); returns their held answers.
  std::vector<ResultGroup> forget(const std::string& source);

  std::size_t open_requests() const;  ///< requests expected but not completely answered

 private:
  // Keyed by the sending participant too, so that another participant naming the same learner
  // and batch cannot hold back (or complete) a real learner's request.
  using Key = std::tuple<std::string, std::string, std::uint64_t, std::uint64_t>;
  struct Open {
    std::size_t outstanding = 0;  ///< answers still to come
    std::vector<WorkResult> held;
    Clock::time_point oldest{};   ///< when the first held answer came
    bool whole = false;           ///< not flushed by running dry
  };
  static ResultGroup group_of(const Key& key, std::vector<WorkResult> results);

  std::chrono::milliseconds max_hold_, max_hold_whole_;
  mutable std::mutex mutex_;
  std::map<Key, Open> open_;
  // The requests holding answers now (a few: those partly answered). The stale and running-dry
  // flushes walk only these: under a flood of one-candidate requests `open_` holds thousands,
  // and walking it on every poll was 16% of a flooded worker's time.
  std::set<Key> holding_;
};

}  // namespace imp::physics
