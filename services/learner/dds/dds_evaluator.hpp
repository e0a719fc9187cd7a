#pragma once
// The learner's distributed evaluator (DDS glue around learn::Dispatcher, which holds every
// rule of who gets what and when it is sent again): publishes the scene, the policy and the
// trajectory request once, verifies the generator's trajectory against its own sampling and
// then holds it (republishes it, so workers that join after the generator stopped get it),
// turns the dispatcher's batches into requests and results into evaluations.

#include "imp/dds/service_runtime.hpp"
#include "imp/learner/best_verifier.hpp"
#include "imp/learner/dispatcher.hpp"
#include "imp/learner/evaluator.hpp"
#include "imp/learner/experiment.hpp"
#include "worker_senders.hpp"

#include <imp/msg/impPubSubTypes.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

namespace imp::learn {

struct DdsEvaluatorOptions {
  DispatcherOptions dispatch;
  double trajectory_wait_s = 30.0;  ///< how long start() waits for imp-generator
  /// A result that would become the best is reproduced by a second worker first
  /// (imp/learner/best_verifier.hpp).
  bool verify_best = true;
};

/// What this process has used so far, from one getrusage call.
struct ProcessUsage {
  double cpu_s = 0.0;  ///< CPU time, user + system, in seconds
  /// Context switches of all its threads, voluntary and involuntary: each is a thread put to
  /// sleep or preempted, which on a virtualised host costs more CPU than the learner's own
  /// work per message.
  std::uint64_t context_switches = 0;
};
ProcessUsage process_usage();

class DdsEvaluator final : public Evaluator {
 public:
  /// When the first request left, and the process's usage then: what the run cost before
  /// it (participant, discovery, the start-up wait, the trajectory) is fixed, not per episode.
  struct FirstRequest {
    bool sent = false;
    std::chrono::steady_clock::time_point at{};
    ProcessUsage usage;
  };

  DdsEvaluator(dds::ServiceRuntime& runtime, const ExperimentSetup& setup,
               DdsEvaluatorOptions options = {});
  ~DdsEvaluator() override;

  /// Publishes the scene, policy and trajectory request and waits for the generator's
  /// trajectory. Throws std::runtime_error when it does not come, has an error, or differs
  /// from the learner's own sampling.
  void start();

  std::size_t free_slots() const override;
  void submit(std::uint64_t id, const std::vector<double>& weights) override;
  void submit_speculative(std::uint64_t id, const std::vector<double>& weights,
                          const Speculation& speculation) override;
  std::optional<EvaluationResult> next_result(std::chrono::milliseconds timeout) override;
  void set_generation(std::size_t candidates) override { dispatcher_.set_generation(candidates); }

  std::size_t live_workers() const { return dispatcher_.live_workers(); }
  const DispatcherCounters& counters() const { return dispatcher_.counters(); }
  const VerifierCounters& verification() const { return verifier_.counters(); }
  /// Statuses and results refused because their sender is not the worker they name.
  const WorkerSenders& senders() const { return senders_; }
  const FirstRequest& first_request() const { return first_request_; }
  /// Messages of this run: requests written, and result samples taken that were ours.
  std::uint64_t requests_sent() const { return batch_; }
  std::uint64_t result_samples() const { return result_samples_; }
  /// Result samples for other learners (or an older incarnation) that reached this one's code:
  /// the result reader's content filter drops the other learners' before.
  std::uint64_t others_results() const { return others_results_; }
  /// Whether the result reader was made with its content filter (on learner_id).
  bool results_filtered() const;
  /// Speculative candidates a worker skipped as moot (speculation.hpp).
  std::uint64_t moot_answers() const { return moot_answers_; }
  /// Notices sent to workers holding a chain's later candidates (speculation.hpp).
  std::uint64_t moot_notices() const { return moot_notices_; }

 private:
  using Clock = std::chrono::steady_clock;
  void pump(std::chrono::milliseconds wait);
  void send_batches();
  /// A request to `worker` with this run's ids and references and the next batch number.
  msg::EpisodeRequest next_request_to(const std::string& worker);
  /// One candidate's answer from `worker` (already checked to be that worker's participant).
  void on_result(const std::string& worker, const msg::CandidateResult& r);
  /// Tells `worker` that candidate `after` of speculation chain `chain` did better.
  void send_moot_notice(const std::string& worker, std::uint64_t chain, std::uint64_t after);

  dds::ServiceRuntime& rt_;
  const ExperimentSetup& setup_;
  DdsEvaluatorOptions options_;
  std::string scene_json_, scene_hash_, trajectory_id_, policy_json_, policy_hash_;
  std::uint64_t incarnation_ = 0;
  std::uint64_t batch_ = 0;
  std::uint64_t result_samples_ = 0;
  std::uint64_t others_results_ = 0;
  std::uint64_t moot_answers_ = 0;
  std::uint64_t moot_notices_ = 0;
  struct Endpoints;
  std::unique_ptr<Endpoints> io_;
  std::string request_writer_;  ///< our request writer's GUID, for the handshake
  std::string own_prefix_;      ///< our participant's GUID prefix (24 hex digits)
  std::uint64_t discoveries_ = 0;  ///< Node::discoveries() when last looked at
  Clock::time_point last_check_{};  ///< when the pump last looked for losses and deadlines
  Dispatcher dispatcher_;
  BestVerifier verifier_;
  WorkerSenders senders_;
  std::deque<EvaluationResult> ready_;
  FirstRequest first_request_;
};

}  // namespace imp::learn
