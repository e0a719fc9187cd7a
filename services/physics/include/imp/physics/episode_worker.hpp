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
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace imp::physics {

/// One candidate of one request.
struct WorkItem {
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
};

enum class WorkStatus : std::int32_t {
  ok = 0,
  invalid_input = 1,
  diverged = 2,
  bad_request = 3,
  not_ready = 4,  ///< the scene, policy or trajectory it names has not arrived (yet)
};

struct WorkResult {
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

/// Runs work items; one per slot thread (it keeps an episode runner per scene and policy).
class EpisodeWorker {
 public:
  explicit EpisodeWorker(const WorkerCatalog& catalog) : catalog_(catalog) {}
  WorkResult run(const WorkItem& item);

 private:
  struct Setup {  // one per (scene, steps, policy): reused across items
    Scene scene;
    std::unique_ptr<policy::Policy> policy;
    policy::ObjectiveSpec objective;
    Impedance base;
    std::unique_ptr<EpisodeRunner> runner;
  };
  Setup& setup_for(const WorkItem& item, const Scene& scene, const PolicyEntry& policy);

  const WorkerCatalog& catalog_;
  std::map<std::string, std::unique_ptr<Setup>> setups_;
};

}  // namespace imp::physics
