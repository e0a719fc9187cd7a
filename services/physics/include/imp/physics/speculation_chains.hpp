#pragma once
// Which queued candidates a worker may skip: a learner's speculative asks come in chains
// (CandidateRequest.chain, idl/imp.idl), each measured against the same value. Once one
// candidate of a chain is answered ok with a finite value better than that, the chain's later
// candidates (larger ids) are moot — the learner would discard them — and the worker answers
// them "moot" instead of running them. The gain is largest on one slot: the candidate after a
// success is skipped the moment the success ends, where it used to run a whole episode.
// Thread-safe (slot threads ask and report). Bounded: the newest `capacity` chains are kept;
// forgetting one only loses a chance to skip.

#include "imp/physics/episode_worker.hpp"

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>

namespace imp::physics {

class SpeculationChains {
 public:
  explicit SpeculationChains(std::size_t capacity = 1024) : capacity_(capacity) {}
  /// Whether `item` is moot: a candidate of its chain with a smaller id did better. Counted
  /// in skipped().
  bool moot(const WorkItem& item) const;
  /// The same, asked while `item` runs (not counted; a worker stops the episode on true).
  bool became_moot(const WorkItem& item) const;
  /// Counts an item stopped while running because it became moot.
  void count_stopped() const;
  /// Notes an item's result: an ok, finite value better than the chain's makes the rest moot.
  void finished(const WorkItem& item, const WorkResult& result);
  /// Notes a learner's notice (EpisodeRequest.moot_chain): `candidate` of `chain` did better on
  /// another worker. `scope` is a WorkItem naming the source, learner and incarnation.
  void notice(const WorkItem& scope, std::uint64_t chain, std::uint64_t candidate);
  /// Candidates found moot so far.
  std::uint64_t skipped() const;

 private:
  static std::string key(const WorkItem& item);
  void record(const std::string& key, std::uint64_t candidate);  // with mutex_ held
  mutable std::mutex mutex_;
  std::size_t capacity_;
  std::map<std::string, std::uint64_t> winners_;  ///< chain -> its smallest better candidate
  std::deque<std::string> order_;                 ///< chains by first win, oldest first
  mutable std::uint64_t skipped_ = 0;
};

/// The answer to a moot item (status moot, no episode run).
WorkResult moot_answer(const WorkItem& item);

}  // namespace imp::physics
