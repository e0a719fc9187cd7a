#pragma once
// The episode worker's logic, without DDS: requests in, results out. The imp-physics
// service (main.cpp) only moves messages between DDS and this class.
//
// A request names a scene and a trajectory by reference (they arrive once, on their own
// topics), carries the policy and objective as JSON and the network's weights. Every request
// gets a result: a malformed or out-of-range request gets status bad_request and a message;
// the worker keeps serving. Results are bit-identical to the in-process learner's
// (learn::evaluate_policy is the same code).

#include "imp/generator/sampled_trajectory.hpp"
#include "imp/learner/policy.hpp"
#include "imp/learner/policy_file.hpp"
#include "imp/physics/episode.hpp"
#include "imp/physics/scene.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace imp::physics {

struct WorkRequest {
  std::string request_id;
  std::string learner_id;
  std::string scene_hash;
  std::string trajectory_id;
  std::string policy_json;  ///< {"policy": ..., "objective": ...}
  std::vector<double> weights;
  std::uint32_t steps = 0;  ///< control steps (<= the scene's); 0 runs no physics (a ping)
  std::uint64_t candidate = 0;
};

enum class WorkStatus : std::int32_t { ok = 0, invalid_input = 1, diverged = 2, bad_request = 3 };

struct WorkResult {
  std::string request_id;
  std::string learner_id;
  std::uint64_t candidate = 0;
  WorkStatus status = WorkStatus::ok;
  std::string message;
  double value = 0.0;
  std::string summary_json;
  double run_time_s = 0.0;
};

class EpisodeWorker {
 public:
  /// Stores a scene under its hash; returns why it is unusable (bad JSON, bad scene), or "".
  std::string add_scene(const std::string& scene_hash, const std::string& json);
  void add_trajectory(const std::string& trajectory_id, gen::SampledTrajectory trajectory);
  bool has_scene(const std::string& hash) const { return scenes_.count(hash) > 0; }
  bool has_trajectory(const std::string& id) const { return trajectories_.count(id) > 0; }

  WorkResult run(const WorkRequest& request);

 private:
  struct Setup {  // one per (scene, steps, policy): reused across requests
    Scene scene;
    std::unique_ptr<learn::Policy> policy;
    learn::ObjectiveSpec objective;
    Impedance base;
    std::unique_ptr<EpisodeRunner> runner;
  };
  Setup& setup_for(const WorkRequest& request);  // throws config::ConfigError

  std::map<std::string, Scene> scenes_;
  std::map<std::string, gen::SampledTrajectory> trajectories_;
  std::map<std::string, std::unique_ptr<Setup>> setups_;
};

}  // namespace imp::physics
