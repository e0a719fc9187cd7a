#pragma once
// Experiment files (JSON): what to learn, on which scene and trajectory, with which
// objective, optimizer, budget and seed. The schema is in docs/experiment-file.md; errors
// name the file, the JSON path and what was expected.
//
// A run directory keeps a self-contained copy (experiment_to_json embeds the scene and the
// trajectory spec), so that a resumed or replotted run never depends on files that changed.

#include "imp/common/json_config.hpp"
#include "imp/generator/sampled_trajectory.hpp"
#include "imp/learner/optimizer.hpp"
#include "imp/policy/policy.hpp"
#include "imp/policy/policy_episode.hpp"
#include "imp/policy/policy_file.hpp"
#include "imp/physics/episode.hpp"
#include "imp/physics/scene.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace imp::learn {

// The policy, network and objective live below the learner (policy/), shared with the
// episode workers; the learner uses them by their plain names.
using policy::Activation;
using policy::evaluate_policy;
using policy::Feature;
using policy::FeedForwardNetwork;
using policy::ImpedanceParam;
using policy::objective_to_json;
using policy::objective_value;
using policy::ObjectiveKind;
using policy::ObjectiveSpec;
using policy::OutputMapping;
using policy::parse_objective;
using policy::parse_policy;
using policy::Policy;
using policy::policy_to_json;
using policy::PolicyEvaluation;
using policy::PolicySpec;
using policy::to_string;

struct ExperimentSpec {
  std::string name;
  nlohmann::json scene;       ///< the scene file's content
  nlohmann::json trajectory;  ///< the trajectory spec's content
  std::string scene_origin;   ///< where they came from (for messages)
  std::string trajectory_origin;
  PolicySpec policy;
  ObjectiveSpec objective;
  std::string algorithm = "dhc";
  nlohmann::json optimizer_parameters = nlohmann::json::object();
  std::size_t budget = 300;  ///< episodes
  std::optional<double> target;
  std::uint64_t seed = 1;    ///< the optimizer's seed
  std::string output_dir = "runs";
};

ExperimentSpec load_experiment(const std::string& path);
/// `base_dir`: where relative scene/trajectory paths are resolved.
ExperimentSpec parse_experiment(const config::Node& node, const std::string& base_dir);
nlohmann::json experiment_to_json(const ExperimentSpec& spec);

/// An experiment ready to evaluate policies: scene, sampled trajectory, policy, objective.
/// Holds one episode runner: not thread-safe, one per thread.
class ExperimentSetup {
 public:
  explicit ExperimentSetup(const ExperimentSpec& spec);  ///< throws config::ConfigError
  const gen::SampledTrajectory& trajectory() const { return trajectory_; }
  const ExperimentSpec& spec() const { return spec_; }
  const physics::Scene& scene() const { return scene_; }
  const Policy& policy() const { return *policy_; }
  const physics::Impedance& base_impedance() const { return base_; }
  OptimizerSettings optimizer_settings() const;

  PolicyEvaluation evaluate(const std::vector<double>& weights, bool record = false);

 private:
  ExperimentSpec spec_;
  physics::Scene scene_;
  gen::SampledTrajectory trajectory_;
  std::unique_ptr<Policy> policy_;
  physics::Impedance base_;
  std::unique_ptr<physics::EpisodeRunner> runner_;
};

}  // namespace imp::learn
