#include "imp/learner/experiment.hpp"

#include "imp/common/input_limits.hpp"

#include "imp/generator/trajectory_spec.hpp"
#include "imp/policy/policy_file.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/scene_file.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace imp::learn {
namespace {

using config::Node;

// A scene or trajectory given inline or as a path relative to the experiment file.
struct Included {
  nlohmann::json content;
  std::string origin;  // the file it came from
  std::string path;    // JSON path of its root inside `origin`
};

Included include(const Node& n, const std::string& base_dir) {
  if (n.is_object()) return {n.json(), n.file(), n.path()};
  std::string path = n.as_string();
  if (!path.empty() && path[0] != '/' && !base_dir.empty()) path = base_dir + "/" + path;
  return {config::load_json_file(path), path, "$"};
}

}  // namespace

ExperimentSpec parse_experiment(const Node& n, const std::string& base_dir) {
  n.expect_keys({"name", "scene", "trajectory", "policy", "objective", "optimizer", "budget",
                 "target", "seed", "output_dir"});
  ExperimentSpec e;
  e.name = n.string("name");
  // It names the run directory (<name>-<date>-<time>): a file name's rules, and no control
  // characters (a NUL cannot be in a file name at all; others garble every listing).
  const bool control = std::any_of(e.name.begin(), e.name.end(), [](char c) {
    return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
  });
  if (e.name.empty() || e.name.size() > 200 || e.name.find('/') != std::string::npos || control) {
    n.at("name").fail("a name of 1 to 200 characters without '/' or control characters (it names "
                      "the run directory)");
  }
  const Included scene = include(n.at("scene"), base_dir);
  const Included trajectory = include(n.at("trajectory"), base_dir);
  e.scene = scene.content;
  e.scene_origin = scene.origin;
  e.trajectory = trajectory.content;
  e.trajectory_origin = trajectory.origin;
  // Validate both now, so that errors point into the file that has them.
  const physics::Scene parsed = physics::parse_scene(Node(e.scene, scene.origin, scene.path));
  gen::parse_trajectory_spec(Node(e.trajectory, trajectory.origin, trajectory.path));

  e.policy = parse_policy(n.at("policy"), parsed.learner().joints.size());
  // The optimizers hold O(n^2) state in the weights: bounded before any of it is allocated.
  const std::size_t weights = Policy(e.policy, parsed.learner().joints.size()).weight_count();
  if (weights > limits::kMaxPolicyWeights) {
    n.at("policy").fail_message("has " + std::to_string(weights) + " weights, at most " +
                                std::to_string(limits::kMaxPolicyWeights));
  }
  if (auto o = n.find("objective")) e.objective = parse_objective(*o);
  if (auto opt = n.find("optimizer")) {
    opt->expect_keys({"algorithm", "parameters"});
    e.algorithm = opt->choice_or("algorithm", {"dhc", "bobyqa", "crs2_lm", "cmaes"}, "dhc");
    if (auto p = opt->find("parameters")) {
      if (!p->is_object()) p->fail("an object");
      e.optimizer_parameters = p->json();
    }
  }
  e.budget = static_cast<std::size_t>(n.integer_in_or("budget", 1, limits::kMaxBudget, 300));
  if (n.has("target")) e.target = n.number("target");
  e.seed = static_cast<std::uint64_t>(n.integer_in_or("seed", 0, limits::kMaxSeed, 1));
  e.output_dir = n.string_or("output_dir", "runs");
  return e;
}

ExperimentSpec load_experiment(const std::string& path) {
  const nlohmann::json doc = config::load_json_file(path);
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return parse_experiment(Node(doc, path), dir);
}

nlohmann::json experiment_to_json(const ExperimentSpec& e) {
  nlohmann::json j = {
      {"name", e.name},
      {"scene", e.scene},
      {"trajectory", e.trajectory},
      {"policy", policy_to_json(e.policy)},
      {"objective", objective_to_json(e.objective)},
      {"optimizer", {{"algorithm", e.algorithm}, {"parameters", e.optimizer_parameters}}},
      {"budget", e.budget},
      {"seed", e.seed},
      {"output_dir", e.output_dir}};
  if (e.target) j["target"] = *e.target;
  return j;
}

ExperimentSetup::ExperimentSetup(const ExperimentSpec& spec) : spec_(spec) {
  scene_ = physics::parse_scene(Node(spec_.scene, spec_.scene_origin));
  const gen::TrajectorySpec traj =
      gen::parse_trajectory_spec(Node(spec_.trajectory, spec_.trajectory_origin));
  try {
    trajectory_ = gen::sample_trajectory(traj, physics::sampling_context(scene_));
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(spec_.trajectory_origin + ": does not fit the scene: " + e.what());
  }
  if (const std::string why = physics::check_trajectory(scene_, trajectory_); !why.empty()) {
    throw config::ConfigError(spec_.trajectory_origin + ": does not fit the scene " +
                              spec_.scene_origin + ": " + why);
  }
  policy_ = std::make_unique<Policy>(spec_.policy, scene_.learner().joints.size());
  base_ = physics::scene_impedance(scene_);
  runner_ = std::make_unique<physics::EpisodeRunner>(scene_);
}

OptimizerSettings ExperimentSetup::optimizer_settings() const {
  OptimizerSettings s;
  s.goal = spec_.objective.goal;
  const std::size_t n = policy_->weight_count();
  s.lower.assign(n, -spec_.policy.weight_bound);
  s.upper.assign(n, spec_.policy.weight_bound);
  s.budget = spec_.budget;
  s.target = spec_.target;
  s.seed = spec_.seed;
  s.parameters = spec_.optimizer_parameters;
  return s;
}

PolicyEvaluation ExperimentSetup::evaluate(const std::vector<double>& weights, bool record) {
  return evaluate_policy(*runner_, trajectory_, *policy_, base_, spec_.objective, weights, record);
}

}  // namespace imp::learn
