#pragma once
// The episode worker's DDS side, shared by imp-physics and imp-arm-bridge --worker (kind
// "hardware"), so that a learner cannot tell them apart: the scene, policy and trajectory
// readers that fill a WorkerCatalog, the request reader that splits requests addressed to this
// worker into WorkItems for a WorkQueue as they arrive, in the middleware's receive thread
// (newest learner incarnation only, at most 256 candidates a request), the result writer (a
// request's answers in one sample), and the imp/service/status heartbeat every 0.5 s and at
// once when the set of matched request writers changes (the handshake, docs/services.md
// "Episode protocol"). What runs the items is the owner's business.

#include "imp/dds/service_runtime.hpp"
#include "imp/physics/episode_worker.hpp"
#include "imp/physics/result_batcher.hpp"
#include "imp/physics/speculation_chains.hpp"
#include "imp/physics/work_queue.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace imp::msg {
class EpisodeRequest;
}

namespace imp::physics {

/// A result that refuses an item without running it (status and message say why).
WorkResult refusal(const WorkItem& item, WorkStatus status, std::string why);

class WorkerNode {
 public:
  /// `slots`: episodes the owner runs at once (when the queue holds no more than that, held
  /// results leave at once: the learner must hear in time to refill the worker).
  WorkerNode(dds::ServiceRuntime& rt, WorkerCatalog& catalog, WorkQueue& queue,
             std::uint32_t slots = 1);
  ~WorkerNode();
  WorkerNode(const WorkerNode&) = delete;
  WorkerNode& operator=(const WorkerNode&) = delete;

  /// Takes new scenes, policies and trajectories into the catalog and requests into the queue
  /// (waiting up to `wait` for requests), and answers parked items past their grace not_ready.
  void poll(std::chrono::milliseconds wait);
  /// Runs one item on a slot's worker (thread-safe), or answers it moot without running it
  /// when an earlier candidate of its speculation chain did better (speculation_chains.hpp).
  WorkResult run(EpisodeWorker& worker, const WorkItem& item);
  /// Speculative candidates answered moot so far.
  std::uint64_t moot_skipped() const { return chains_.skipped(); }
  /// Requests addressed to other workers that reached this one's code so far (the request
  /// reader's content filter drops them before; 0 unless it could not be made).
  std::uint64_t others_requests() const { return others_requests_.load(); }
  /// Gives one result (thread-safe: slot threads call it); it leaves with the rest of its
  /// request, in one sample (result_batcher.hpp).
  void send(const WorkResult& result);
  /// imp/service/status every 0.5 s, or at once when the matched request writers changed.
  void heartbeat(const std::string& state, std::uint32_t slots, std::uint32_t in_flight,
                 std::uint64_t completed);
  /// The last "stopping" status, with the real slot count (learners hand queued work over).
  void announce_stopping(std::uint32_t slots, std::uint32_t in_flight, std::uint64_t completed);
  /// Sends every result still held, then waits until the learners have them.
  void wait_results_acknowledged(std::chrono::milliseconds timeout);

 private:
  struct Endpoints;
  struct OverShare {
    std::uint64_t refused = 0;
    std::chrono::steady_clock::time_point last_answer{}, last_log{};
  };
  void write(const std::vector<ResultGroup>& groups);
  void retire_result_instances();  // with results_mutex_ held
  // A request the queue cannot take (its source is over its share): dropped, and answered
  // (all its candidates not_ready) at most once a second per source.
  void refuse_over_share(const std::string& source, const msg::EpisodeRequest& m);
  // The request reader's gate (receive thread): a request for another worker, or from a source
  // over its share of the queue (but one a second per source, which take_request answers), is
  // dropped on arrival and counted: under a flood the worker otherwise decoded and split
  // every request only to drop it (the gate's name is from when the poll thread took them).
  bool worth_waking_for(const msg::EpisodeRequest& m, const std::string& writer);
  // A request that passed the gate, in the receive thread: split into items for the queue, so
  // that an idle slot starts it without a hop through the poll thread (the round trip).
  void take_request(const msg::EpisodeRequest& m, const std::string& writer);
  dds::ServiceRuntime& rt_;
  std::uint32_t slots_;
  WorkerCatalog& catalog_;
  WorkQueue& queue_;
  std::unique_ptr<Endpoints> endpoints_;
  ResultBatcher batcher_;
  SpeculationChains chains_;
  std::mutex results_mutex_;
  // Guards what take_request (receive thread) and poll share: incarnations_, refusals_,
  // evicted_, item_parked_.
  std::mutex requests_mutex_;
  std::condition_variable request_cv_;  // an item was parked: poll rechecks it soon
  bool item_parked_ = false;
  std::map<std::string, std::uint64_t> incarnations_;  // newest seen per learner id
  std::map<std::string, OverShare> refusals_;          // by source, while it is refused
  std::mutex gate_mutex_;                               // guards gate_passed_ (receive thread)
  std::map<std::string, std::chrono::steady_clock::time_point> gate_passed_;  // over-share sources
  std::uint64_t evicted_ = 0;           // items evicted from a full queue for a smaller source
  std::atomic<std::uint64_t> others_requests_{0};  // addressed to another worker (the gate)
  // Result instances (one per learner id) by their last write, guarded by results_mutex_.
  // The writer holds 256 instances and Fast DDS frees one only once it is unregistered and
  // every reader acknowledged that: without this, 256 learner ids (a new one per request is
  // enough) left the worker unable to answer any new learner, also after they were gone.
  std::map<std::string, std::chrono::steady_clock::time_point> result_instances_;
  std::chrono::steady_clock::time_point last_status_;
  std::vector<std::string> announced_;
};

}  // namespace imp::physics
