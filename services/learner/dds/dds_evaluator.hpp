#pragma once
// The learner's distributed evaluator (DDS glue): dispatches candidates to the episode
// workers it discovers on imp/service/status, at most `slots` in flight per worker, and
// returns their results.
// - Nothing is lost: a request whose worker goes silent (no status for lost_after_s) or
//   stops, or that passes its deadline, is sent again to another worker; a late duplicate
//   result is ignored (one result per candidate).
// - Deterministic: workers of the same build return bit-identical values, so the learner's
//   committed run does not depend on which worker answered or when.
// - Scenes and trajectories travel once, by reference: the scene on imp/scene, the trajectory
//   sampled by imp-generator on imp/trajectory (checked bit for bit against the learner's own
//   sampling before any work is sent).

#include "imp/dds/service_runtime.hpp"
#include "imp/learner/evaluator.hpp"
#include "imp/learner/experiment.hpp"

#include <imp/msg/impPubSubTypes.h>

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <string>

namespace imp::learn {

struct DdsEvaluatorOptions {
  double lost_after_s = 2.0;   ///< a worker without status for this long is lost
  /// A request unanswered this long is sent again (to the least loaded worker). Hardware
  /// workers get twice the episode's real-time duration on top. Short, because a request
  /// written before a new worker's reader matched is lost (the request topic is volatile).
  double deadline_s = 3.0;
  /// The deadline for a worker that has not answered this learner yet: the request most
  /// likely to be lost is the first one after discovery (Fast DDS 2.9 cannot tell which
  /// readers a writer matched, so the learner cannot wait for exactly that).
  double first_answer_deadline_s = 0.5;
  double trajectory_wait_s = 30.0;  ///< how long start() waits for imp-generator
  /// Requests queued at a worker beyond its slots, so that it starts the next episode as soon
  /// as one ends instead of waiting a round trip (pipelining).
  std::uint32_t queue_ahead = 1;
};

class DdsEvaluator final : public Evaluator {
 public:
  DdsEvaluator(dds::ServiceRuntime& runtime, const ExperimentSetup& setup,
               DdsEvaluatorOptions options = {});
  ~DdsEvaluator() override;

  /// Publishes the scene and the trajectory request and waits for the generator's trajectory.
  /// Throws std::runtime_error when it does not come, has an error, or differs from the
  /// learner's own sampling.
  void start();

  std::size_t free_slots() const override;
  void submit(std::uint64_t id, const std::vector<double>& weights) override;
  std::optional<EvaluationResult> next_result(std::chrono::milliseconds timeout) override;

  std::size_t live_workers() const { return workers_.size(); }
  std::size_t resent() const { return resent_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Worker {
    std::uint32_t slots = 0;
    bool hardware = false;                // runs episodes in real time
    bool answered = false;                // has returned a result to this learner
    std::set<std::uint64_t> outstanding;  // my candidates it holds
    Clock::time_point last_seen;
  };
  struct Pending {
    std::vector<double> weights;
    std::string worker;  // empty: waiting for a free slot
    std::uint32_t attempt = 0;
    Clock::time_point sent;
  };

  void pump(std::chrono::milliseconds wait);
  void dispatch();
  void send(std::uint64_t id, Pending& p, const std::string& worker);
  void requeue(std::uint64_t id, Pending& p, const char* why);

  dds::ServiceRuntime& rt_;
  const ExperimentSetup& setup_;
  DdsEvaluatorOptions options_;
  std::string scene_json_, scene_hash_, trajectory_id_, policy_json_;
  struct Endpoints;
  std::unique_ptr<Endpoints> io_;
  std::map<std::string, Worker> workers_;
  std::map<std::uint64_t, Pending> pending_;
  std::deque<std::uint64_t> unassigned_;
  std::set<std::uint64_t> delivered_;
  std::deque<EvaluationResult> ready_;
  std::size_t resent_ = 0;
};

}  // namespace imp::learn
