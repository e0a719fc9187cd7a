#include "imp/policy/policy_file.hpp"

#include "imp/common/input_limits.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <string>

namespace imp::policy {
namespace {

using config::Node;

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
      // An empty list would be an output that sets nothing (and, as the only one, a network
      // with no output layer): a mistake, not a way to switch an output off.
      if (js->size() == 0) {
        js->fail("a non-empty array of joint indices (leave \"joints\" out for every joint)");
      }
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
      if (!(r[0] >= 0.0 && r[0] < r[1] && r[1] <= limits::kMaxGain)) {
        pair.fail("[lower, upper] with 0 <= lower < upper <= 1e9");
      }
      if (log_scale && !(r[0] > 0.0)) pair.fail("lower > 0 for a log scale");
      // The log mapping is lower * (upper / lower)^y: a ratio past the largest double (a lower
      // bound of 1e-308) would map every weight to infinity, refused by the episode.
      if (log_scale && !std::isfinite(r[1] / r[0])) {
        pair.fail("a log-scale [lower, upper] whose ratio upper / lower is a finite number");
      }
      // Two outputs for one parameter of one joint: the later one would silently win.
      for (const OutputMapping& earlier : policy.outputs) {
        if (earlier.param == param && earlier.joint == which[k]) {
          o.fail_message(std::string("sets ") + o.string("param") + " of joint " +
                         std::to_string(which[k]) + ", which an earlier output already sets");
        }
      }
      policy.outputs.push_back({param, which[k], r[0], r[1], log_scale});
    }
  }
}

}  // namespace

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
      else if (name == "partner_frequency") p.inputs.push_back(Feature::partner_frequency);
      else if (name == "partner_phase") p.inputs.push_back(Feature::partner_phase);
      else f.fail("one of 'joint_error', 'joint_velocity', 'interaction_force', 'spring_energy', "
                  "'partner_frequency', 'partner_phase'");
    }
  }
  if (auto hidden = n.find("hidden")) {
    if (hidden->size() > 8) hidden->fail("at most 8 hidden layers");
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


nlohmann::json policy_to_json(const PolicySpec& policy) {
  nlohmann::json outputs = nlohmann::json::array();
  for (const OutputMapping& o : policy.outputs) {
    outputs.push_back({{"param", to_string(o.param)},
                       {"joints", {o.joint}},
                       {"range", {o.lower, o.upper}},
                       {"scale", o.log_scale ? "log" : "linear"}});
  }
  nlohmann::json inputs = nlohmann::json::array();
  for (Feature f : policy.inputs) inputs.push_back(to_string(f));
  return {{"inputs", inputs},
          {"hidden", policy.hidden},
          {"weight_bound", policy.weight_bound},
          {"outputs", outputs}};
}

nlohmann::json objective_to_json(const ObjectiveSpec& o) {
  return {{"type", to_string(o.kind)}, {"goal", o.goal == Goal::maximize ? "maximize" : "minimize"}};
}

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

}  // namespace imp::policy
