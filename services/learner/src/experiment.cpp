#include "imp/learner/experiment.hpp"

#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/scene_file.hpp"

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

ImpedanceParam parse_param(const Node& n) {
  const std::string p = n.choice("param", {"kp", "ki", "kd", "max_impulse"});
  if (p == "ki") return ImpedanceParam::ki;
  if (p == "kd") return ImpedanceParam::kd;
  if (p == "max_impulse") return ImpedanceParam::max_impulse;
  return ImpedanceParam::kp;
}

void parse_outputs(const Node& list, std::size_t joints, PolicySpec& policy) {
  if (list.size() == 0) list.fail("a non-empty array of outputs");
  for (std::size_t g = 0; g < list.size(); ++g) {
    const Node o = list[g];
    o.expect_keys({"param", "joints", "range", "scale"});
    const ImpedanceParam param = parse_param(o);
    std::vector<std::size_t> which;
    if (auto js = o.find("joints")) {
      for (std::size_t i = 0; i < js->size(); ++i) {
        const long long j = (*js)[i].as_integer();
        if (j < 0 || j >= static_cast<long long>(joints)) {
          (*js)[i].fail("a joint index in [0, " + std::to_string(joints - 1) + "]");
        }
        which.push_back(static_cast<std::size_t>(j));
      }
    } else {
      for (std::size_t j = 0; j < joints; ++j) which.push_back(j);
    }
    const bool log_scale = o.choice_or("scale", {"linear", "log"}, "linear") == "log";
    const Node range = o.at("range");
    for (std::size_t k = 0; k < which.size(); ++k) {
      // "range": [lo, hi] for every joint, or [[lo, hi], ...] one per listed joint.
      const bool per_joint = range.size() > 0 && range[0].is_array();
      if (per_joint && range.size() != which.size()) {
        range.fail("one [lower, upper] pair per listed joint (" + std::to_string(which.size()) + ")");
      }
      const Node pair = per_joint ? range[k] : range;
      const std::vector<double> r = pair.as_numbers(2);
      if (!(r[0] >= 0.0 && r[0] < r[1])) pair.fail("[lower, upper] with 0 <= lower < upper");
      if (log_scale && !(r[0] > 0.0)) pair.fail("lower > 0 for a log scale");
      policy.outputs.push_back({param, which[k], r[0], r[1], log_scale});
    }
  }
}

PolicySpec parse_policy(const Node& n, std::size_t joints) {
  n.expect_keys({"inputs", "hidden", "outputs", "weight_bound"});
  PolicySpec p;
  if (auto inputs = n.find("inputs")) {
    for (std::size_t i = 0; i < inputs->size(); ++i) {
      const Node f = (*inputs)[i];
      const std::string name = f.as_string();
      if (name == "joint_error") p.inputs.push_back(Feature::joint_error);
      else if (name == "joint_velocity") p.inputs.push_back(Feature::joint_velocity);
      else if (name == "interaction_force") p.inputs.push_back(Feature::interaction_force);
      else if (name == "spring_energy") p.inputs.push_back(Feature::spring_energy);
      else f.fail("one of 'joint_error', 'joint_velocity', 'interaction_force', 'spring_energy'");
    }
  }
  if (auto hidden = n.find("hidden")) {
    for (std::size_t i = 0; i < hidden->size(); ++i) {
      const long long h = (*hidden)[i].as_integer();
      if (h < 1 || h > 1000) (*hidden)[i].fail("a layer size in [1, 1000]");
      p.hidden.push_back(static_cast<std::size_t>(h));
    }
  }
  p.weight_bound = n.number_in_or("weight_bound", 1e-6, 1e6, p.weight_bound);
  parse_outputs(n.at("outputs"), joints, p);
  return p;
}

ObjectiveSpec parse_objective(const Node& n) {
  ObjectiveSpec o;
  std::string type;
  std::optional<std::string> goal;
  if (n.is_string()) {
    type = n.as_string();
  } else {
    n.expect_keys({"type", "goal"});
    type = n.string("type");
    if (n.has("goal")) goal = n.choice("goal", {"maximize", "minimize"});
  }
  if (type == "mean_elastic_energy") o.kind = ObjectiveKind::mean_elastic_energy;
  else if (type == "mean_spring_energy") o.kind = ObjectiveKind::mean_spring_energy;
  else if (type == "energy_transferred") o.kind = ObjectiveKind::energy_transferred;
  else if (type == "tracking_error") o.kind = ObjectiveKind::tracking_error;
  else {
    (n.is_string() ? n : n.at("type"))
        .fail("one of 'mean_elastic_energy', 'mean_spring_energy', 'energy_transferred', "
              "'tracking_error'");
  }
  o.goal = o.kind == ObjectiveKind::tracking_error ? Goal::minimize : Goal::maximize;
  if (goal) o.goal = *goal == "minimize" ? Goal::minimize : Goal::maximize;
  return o;
}

}  // namespace

const char* to_string(ObjectiveKind kind) {
  switch (kind) {
    case ObjectiveKind::mean_elastic_energy: return "mean_elastic_energy";
    case ObjectiveKind::mean_spring_energy: return "mean_spring_energy";
    case ObjectiveKind::energy_transferred: return "energy_transferred";
    case ObjectiveKind::tracking_error: return "tracking_error";
  }
  return "?";
}

double objective_value(const ObjectiveSpec& objective, const physics::EpisodeSummary& s) {
  if (s.status != physics::EpisodeStatus::ok) return std::numeric_limits<double>::quiet_NaN();
  switch (objective.kind) {
    case ObjectiveKind::mean_elastic_energy: return s.mean_elastic_energy;
    case ObjectiveKind::mean_spring_energy: return s.mean_spring_energy;
    case ObjectiveKind::energy_transferred: return s.energy_transferred;
    case ObjectiveKind::tracking_error: {
      double sum = 0.0;
      for (double e : s.tracking_rmse) sum += e;
      return s.tracking_rmse.empty() ? 0.0 : sum / static_cast<double>(s.tracking_rmse.size());
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

ExperimentSpec parse_experiment(const Node& n, const std::string& base_dir) {
  n.expect_keys({"name", "scene", "trajectory", "policy", "objective", "optimizer", "budget",
                 "target", "seed", "output_dir"});
  ExperimentSpec e;
  e.name = n.string("name");
  if (e.name.empty() || e.name.find('/') != std::string::npos) {
    n.at("name").fail("a non-empty name without '/' (it names the run directory)");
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
  if (auto o = n.find("objective")) e.objective = parse_objective(*o);
  if (auto opt = n.find("optimizer")) {
    opt->expect_keys({"algorithm", "parameters"});
    e.algorithm = opt->choice_or("algorithm", {"dhc", "bobyqa", "crs2_lm"}, "dhc");
    if (auto p = opt->find("parameters")) {
      if (!p->is_object()) p->fail("an object");
      e.optimizer_parameters = p->json();
    }
  }
  e.budget = static_cast<std::size_t>(n.integer_in_or("budget", 1, 100000000, 300));
  if (n.has("target")) e.target = n.number("target");
  e.seed = static_cast<std::uint64_t>(n.integer_in_or("seed", 0, 1LL << 53, 1));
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
  nlohmann::json outputs = nlohmann::json::array();
  for (const OutputMapping& o : e.policy.outputs) {
    outputs.push_back({{"param", to_string(o.param)},
                       {"joints", {o.joint}},
                       {"range", {o.lower, o.upper}},
                       {"scale", o.log_scale ? "log" : "linear"}});
  }
  nlohmann::json inputs = nlohmann::json::array();
  for (Feature f : e.policy.inputs) inputs.push_back(to_string(f));
  nlohmann::json j = {
      {"name", e.name},
      {"scene", e.scene},
      {"trajectory", e.trajectory},
      {"policy",
       {{"inputs", inputs},
        {"hidden", e.policy.hidden},
        {"weight_bound", e.policy.weight_bound},
        {"outputs", outputs}}},
      {"objective",
       {{"type", to_string(e.objective.kind)},
        {"goal", e.objective.goal == Goal::maximize ? "maximize" : "minimize"}}},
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
  physics::EpisodeOptions options;
  options.record = record;
  if (policy_->state_dependent()) {
    options.on_step = [this, &weights](const physics::StepObservation& obs,
                                       physics::Impedance& imp) {
      imp = policy_->impedance(weights, policy_->features(obs), base_);
    };
  }
  PolicyEvaluation out;
  out.episode = runner_->run(trajectory_, policy_->impedance(weights, base_), options);
  out.value = objective_value(spec_.objective, out.episode.summary);
  return out;
}

}  // namespace imp::learn
