#pragma once
// The episode worker's logic, without DDS: work items in, results out. The imp-physics
// service (main.cpp) only moves messages between DDS and these classes.
//
// A request names a scene, a policy (network shape, parameter ranges, objective) and a
// trajectory by reference — each arrives once, on its own topic, into the WorkerCatalog —
// and carries one or more candidates' weights; each candidate is one WorkItem. Every item
// gets a result: a malformed or out-of-range item gets status bad_request and a message, one
// whose references have not arrived yet gets not_ready; the worker keeps serving. Results
// are bit-identical to the in-process learner's (policy::evaluate_policy is the same code).

#include "imp/generator/sampled_trajectory.hpp"
#include "imp/physics/episode.hpp"
#include "imp/physics/scene.hpp"
#include "imp/policy/policy.hpp"
#include "imp/policy/policy_file.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace imp::physics {

/// One candidate of one request.
struct WorkItem {
  /// Who sent it: the GUID prefix (24 hex digits) of the request's writer, i.e. its
  /// participant. The queue shares the worker between sources first, so that learner ids,
  /// which any sender may choose, buy no extra share (work_queue.hpp).
  std::string source;
  std::string learner_id;
  std::uint64_t incarnation = 0;  ///< the learner process's start time (ns): ids never repeat
  std::uint64_t batch = 0;        ///< the request it came in
  std::string scene_hash;
  std::string trajectory_id;
  std::string policy_hash;
  std::uint32_t steps = 0;  ///< control steps (<= the scene's); 0 runs no physics (a ping)
  std::uint64_t candidate = 0;
  std::uint32_t attempt = 0;
  std::vector<double> weights;
  std::chrono::steady_clock::time_point received{};  ///< when the worker took it (queue time)
  /// Its speculation chain (CandidateRequest.chain; 0: none) and the value a candidate of the
  /// chain must do better than to make the later ones moot (speculation_chains.hpp).
  std::uint64_t chain = 0;
  double chain_beat = 0.0;
  bool chain_maximize = true;
};

enum class WorkStatus : std::int32_t {
  ok = 0,
  invalid_input = 1,
  diverged = 2,
  bad_request = 3,
  not_ready = 4,  ///< the scene, policy or trajectory it names has not arrived (yet)
  moot = 5,       ///< skipped: an earlier candidate of its speculation chain did better
};

struct WorkResult {
  std::string source;  ///< the item's source (WorkItem::source); not sent
  std::string learner_id;
  std::uint64_t incarnation = 0;
  std::uint64_t batch = 0;
  std::uint64_t candidate = 0;
  std::uint32_t attempt = 0;
  WorkStatus status = WorkStatus::ok;
  std::string message;
  double value = 0.0;
  EpisodeSummary summary;
  double run_time_s = 0.0;
  double queue_s = 0.0;  ///< from `received` to the start of the episode
};

/// A result addressed to `item`'s learner and candidate, value NaN, nothing else filled in.
WorkResult answer_to(const WorkItem& item);

/// What imp/policy carries: the policy (parsed against a scene's joints when it is used
/// with one) and its validated objective.
struct PolicyEntry {
  nlohmann::json policy;
  policy::ObjectiveSpec objective;
};

/// Scenes, policies and trajectories received so far, shared by a worker's slot threads.
/// Each is validated once, when it arrives; what is stored is immutable.
class WorkerCatalog {
 public:
  /// Stores a scene under its hash; returns why it is unusable (hash mismatch, bad JSON,
  /// bad scene), or "".
  std::string add_scene(const std::string& scene_hash, const std::string& json);
  /// {"policy": ..., "objective": ...}; the joint indices are checked when it is used with
  /// a scene. Returns why it is unusable, or "".
  std::string add_policy(const std::string& policy_hash, const std::string& json);
  void add_trajectory(const std::string& trajectory_id, gen::SampledTrajectory trajectory);

  std::shared_ptr<const Scene> scene(const std::string& hash) const;
  std::shared_ptr<const PolicyEntry> policy(const std::string& hash) const;
  std::shared_ptr<const gen::SampledTrajectory> trajectory(const std::string& id) const;
  /// "" when everything the item names is here, else what is missing (for not_ready).
  std::string missing(const WorkItem& item) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const Scene>> scenes_;
  std::map<std::string, std::shared_ptr<const PolicyEntry>> policies_;
  std::map<std::string, std::shared_ptr<const gen::SampledTrajectory>> trajectories_;
};

/// One checked candidate, handed to an episode backend: the scene (timing.steps set to the
/// item's steps), its trajectory, the parsed policy, the scene's impedance, the weights.
struct EpisodeJob {
  const WorkItem& item;
  const Scene& scene;
  const gen::SampledTrajectory& trajectory;
  const policy::Policy& policy;
  const Impedance& base;
  const std::vector<double>& weights;
};

/// What a backend other than the simulator returns: the summary (the value follows from it
/// through the policy's objective, as in the simulator) or, with `retry_later`, why the episode
/// could not run now through no fault of the candidate (e-stop, the arm in fault): answered
/// not_ready, so the learner sends it again without counting an attempt.
struct EpisodeOutcome {
  EpisodeSummary summary;
  bool retry_later = false;
};

/// Runs work items; one per slot thread (it keeps an episode runner per scene and policy).
/// By default episodes run in the Bullet simulator; a worker given a `backend` (the arm
/// bridge's hardware episodes) runs them there instead, after the same checks, and a
/// `scene_check` refuses scenes that backend cannot run (bad_request with its reason).
class EpisodeWorker {
 public:
  using Backend = std::function<EpisodeOutcome(const EpisodeJob&)>;
  using SceneCheck = std::function<std::string(const Scene&)>;
  explicit EpisodeWorker(const WorkerCatalog& catalog) : catalog_(catalog) {}
  EpisodeWorker(const WorkerCatalog& catalog, Backend backend, SceneCheck scene_check)
      : catalog_(catalog), backend_(std::move(backend)), scene_check_(std::move(scene_check)) {}
  /// `keep_going` (simulator only): asked during the episode; false stops it, answered moot.
  WorkResult run(const WorkItem& item, std::function<bool()> keep_going = {});

 private:
  struct Setup {  // one per (scene, steps, policy): reused across items
    Scene scene;
    std::unique_ptr<policy::Policy> policy;
    policy::ObjectiveSpec objective;
    Impedance base;
    std::unique_ptr<EpisodeRunner> runner;  // the simulator's (none with a backend)
    std::string refused;                    // why scene_check refused the scene, or ""
  };
  Setup& setup_for(const WorkItem& item, const Scene& scene, const PolicyEntry& policy);

  const WorkerCatalog& catalog_;
  Backend backend_;
  SceneCheck scene_check_;
  std::map<std::string, std::unique_ptr<Setup>> setups_;
};

}  // namespace imp::physics
