#include "imp/generator/trajectory_spec.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace imp::gen {
namespace {

using config::Node;

// Every number of a spec has an upper bound too (docs/input-limits.md): 1e9 is far above any
// amplitude, frequency, period or velocity a trajectory can use, and keeps products finite.
constexpr double kMaxValue = 1e9;

/// An optional number that must be in (0, 1e9].
double positive_or(const Node& node, std::string_view key, double fallback) {
  if (!node.has(key)) return fallback;
  const Node n = node.at(key);
  const double v = n.as_number();
  if (!(v > 0.0)) n.fail("a positive number");
  if (v > kMaxValue) n.fail("a number <= 1e9");
  return v;
}

/// An optional number that must be in [0, 1e9].
double non_negative_or(const Node& node, std::string_view key, double fallback) {
  if (!node.has(key)) return fallback;
  const Node n = node.at(key);
  const double v = n.as_number();
  if (!(v >= 0.0)) n.fail("a number >= 0");
  if (v > kMaxValue) n.fail("a number <= 1e9");
  return v;
}

std::uint64_t seed_or(const Node& node, std::uint64_t fallback) {
  return static_cast<std::uint64_t>(node.integer_in_or(
      "seed", 0, std::numeric_limits<long long>::max(), static_cast<long long>(fallback)));
}

JointTargetsSpec parse_joints(const Node& node) {
  if (!node.is_object()) node.fail("an object");
  const std::string type = node.choice("type", {"hold", "random_interpolated"});
  JointTargetsSpec out;
  if (type == "hold") {
    node.expect_keys({"type"});
    out.kind = HoldSpec{};
    return out;
  }
  node.expect_keys({"type", "seed", "waypoints", "margin", "max_velocity", "max_acceleration"});
  RandomTrajectorySpec r;
  r.seed = seed_or(node, r.seed);
  r.waypoints = static_cast<std::size_t>(
      node.integer_in_or("waypoints", 1, 1000, static_cast<long long>(r.waypoints)));
  r.margin = non_negative_or(node, "margin", r.margin);
  r.max_velocity = positive_or(node, "max_velocity", r.max_velocity);
  r.max_acceleration = positive_or(node, "max_acceleration", r.max_acceleration);
  out.kind = r;
  return out;
}

/// A number, or [lo, hi] with lo <= hi that the seed draws from; `positive`: > 0, else >= 0.
SeededRange range_or(const Node& node, std::string_view key, SeededRange fallback, bool positive) {
  if (!node.has(key)) return fallback;
  const Node n = node.at(key);
  const char* what = positive ? "a positive number or a range [lo, hi] of positive numbers"
                              : "a number >= 0 or a range [lo, hi] of numbers >= 0";
  SeededRange r;
  if (n.is_array()) {
    if (n.size() != 2) n.fail(what);
    r.lo = n[0].as_number();
    r.hi = n[1].as_number();
    if (!(r.lo <= r.hi)) n.fail("a range [lo, hi] with lo <= hi");
  } else {
    r.lo = r.hi = n.as_number();
  }
  if (positive ? !(r.lo > 0.0) : !(r.lo >= 0.0)) n.fail(what);
  return r;
}

FrequencyModulation parse_modulation(const Node& node) {
  if (!node.is_object()) node.fail("an object");
  const std::string type = node.choice("type", {"constant", "chirp", "steps"});
  FrequencyModulation m;
  if (type == "constant") {
    node.expect_keys({"type"});
    return m;
  }
  if (type == "chirp") {
    node.expect_keys({"type", "end_period", "start_time", "duration", "seed"});
    m.kind = FrequencyModulationKind::chirp;
    m.end_period = positive_or(node, "end_period", m.end_period);
    m.start_time = range_or(node, "start_time", m.start_time, false);
    m.duration = range_or(node, "duration", m.duration, true);
  } else {
    node.expect_keys({"type", "periods", "dwell", "seed"});
    m.kind = FrequencyModulationKind::steps;
    const Node periods = node.at("periods");
    if (!periods.is_array() || periods.size() < 1 || periods.size() > 1000) {
      periods.fail("an array of 1 to 1000 positive periods (s)");
    }
    for (std::size_t i = 0; i < periods.size(); ++i) {
      const double p = periods[i].as_number();
      if (!(p > 0.0)) periods[i].fail("a positive period (s)");
      m.periods.push_back(p);
    }
    m.dwell = range_or(node, "dwell", m.dwell, true);
  }
  m.seed = seed_or(node, m.seed);
  return m;
}

LemniscateSpec parse_lemniscate(const Node& node) {
  node.expect_keys({"type", "shape", "centre", "size", "plane", "period", "phase", "modulation"});
  LemniscateSpec l;
  if (node.has("shape")) {
    l.shape = node.choice("shape", {"bernoulli", "gerono"}) == "gerono"
                  ? LemniscateShape::gerono
                  : LemniscateShape::bernoulli;
  }
  if (node.has("centre")) l.centre = node.at("centre").as_vector3();
  l.size = positive_or(node, "size", l.size);
  if (node.has("plane")) {
    const std::string plane = node.choice("plane", {"xy", "xz", "yz"});
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
    const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    if (plane == "xy") {
      l.axis_u = x;
      l.axis_v = y;
    } else if (plane == "xz") {
      l.axis_u = x;
      l.axis_v = z;
    } else {
      l.axis_u = y;
      l.axis_v = z;
    }
  }
  l.period = positive_or(node, "period", l.period);
  l.phase = node.number_or("phase", l.phase);
  if (auto m = node.find("modulation")) l.modulation = parse_modulation(*m);
  return l;
}

ForceSignalSpec parse_force(const Node& node) {
  ForceSignalSpec f;
  const std::string signal =
      node.choice_or("signal", {"step", "sine", "chirp", "multisine", "prbs"}, "sine");
  // Only the parameters that the chosen signal uses are accepted: a key that would be
  // silently ignored is as likely a mistake as a typo.
  if (signal == "step") {
    f.kind = ForceSignalKind::step;
    node.expect_keys({"type", "signal", "amplitude", "direction", "start_time"});
  } else if (signal == "sine") {
    f.kind = ForceSignalKind::sine;
    node.expect_keys({"type", "signal", "amplitude", "direction", "start_time", "frequency"});
  } else if (signal == "chirp") {
    f.kind = ForceSignalKind::chirp;
    node.expect_keys({"type", "signal", "amplitude", "direction", "start_time", "frequency",
                      "end_frequency", "duration"});
  } else if (signal == "multisine") {
    f.kind = ForceSignalKind::multisine;
    node.expect_keys({"type", "signal", "amplitude", "direction", "start_time", "frequency",
                      "end_frequency", "components"});
  } else {
    f.kind = ForceSignalKind::prbs;
    node.expect_keys({"type", "signal", "amplitude", "direction", "start_time", "dwell", "seed"});
  }
  f.amplitude = non_negative_or(node, "amplitude", f.amplitude);
  if (node.has("direction")) {
    const Node d = node.at("direction");
    const Eigen::Vector3d v = d.as_vector3();
    if (!(v.norm() > 0.0)) d.fail("a non-zero vector");
    f.direction = v.normalized();
  }
  f.start_time = node.number_or("start_time", f.start_time);
  f.frequency = positive_or(node, "frequency", f.frequency);
  f.end_frequency = positive_or(node, "end_frequency", f.end_frequency);
  f.duration = positive_or(node, "duration", f.duration);
  f.components = static_cast<std::size_t>(
      node.integer_in_or("components", 1, 100, static_cast<long long>(f.components)));
  f.dwell = positive_or(node, "dwell", f.dwell);
  f.seed = seed_or(node, f.seed);
  return f;
}

PartnerSpec parse_partner(const Node& node) {
  if (!node.is_object()) node.fail("an object");
  const std::string type = node.choice("type", {"none", "lemniscate", "force"});
  PartnerSpec out;
  if (type == "none") {
    node.expect_keys({"type"});
    out.kind = NoPartnerSpec{};
  } else if (type == "lemniscate") {
    out.kind = parse_lemniscate(node);
  } else {
    out.kind = parse_force(node);
  }
  return out;
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("sample_trajectory: " + message);
}

}  // namespace

TrajectorySpec parse_trajectory_spec(const Node& node) {
  node.expect_keys({"joints", "partner"});
  TrajectorySpec spec;
  if (auto joints = node.find("joints")) spec.joints = parse_joints(*joints);
  if (auto partner = node.find("partner")) spec.partner = parse_partner(*partner);
  return spec;
}

TrajectorySpec load_trajectory_spec(const std::string& path) {
  const nlohmann::json json = config::load_json_file(path);
  return parse_trajectory_spec(Node(json, path));
}

SampledTrajectory sample_trajectory(const TrajectorySpec& spec, const SamplingContext& context) {
  const std::size_t joints = context.start.size();
  require(context.lower.size() == joints && context.upper.size() == joints,
          "start, lower and upper must have the same size (got " + std::to_string(joints) + ", " +
              std::to_string(context.lower.size()) + ", " + std::to_string(context.upper.size()) +
              ")");
  require(context.steps >= 1, "steps must be >= 1");
  require(context.control_period > 0.0 && std::isfinite(context.control_period),
          "control_period must be positive and finite");
  for (std::size_t j = 0; j < joints; ++j) {
    require(context.lower[j] < context.upper[j],
            "joint " + std::to_string(j) + ": lower limit must be below the upper limit");
    require(context.start[j] >= context.lower[j] && context.start[j] <= context.upper[j],
            "joint " + std::to_string(j) + ": start posture outside the joint limits");
  }

  const std::size_t samples = context.steps + 1;
  SampledTrajectory out;
  out.control_period = context.control_period;
  out.steps = context.steps;
  out.joints = joints;

  if (const auto* random = std::get_if<RandomTrajectorySpec>(&spec.joints.kind)) {
    RandomTrajectorySpec r = *random;
    if (context.seed_override) r.seed = *context.seed_override;
    JointSamples js = random_interpolated_trajectory(r, context.start, context.lower, context.upper,
                                                     context.control_period, samples);
    out.q_target = std::move(js.q);
    out.qd_target = std::move(js.qd);
  } else {  // hold
    out.q_target.reserve(samples * joints);
    for (std::size_t k = 0; k < samples; ++k) {
      out.q_target.insert(out.q_target.end(), context.start.begin(), context.start.end());
    }
    out.qd_target.assign(samples * joints, 0.0);
  }

  auto time = [&](std::size_t k) { return static_cast<double>(k) * context.control_period; };
  if (const auto* path = std::get_if<LemniscateSpec>(&spec.partner.kind)) {
    LemniscateSpec l = *path;
    if (context.seed_override) l.modulation.seed = *context.seed_override;
    const Lemniscate curve(l);
    out.partner = PartnerKind::path;
    out.partner_position.reserve(samples);
    out.partner_velocity.reserve(samples);
    for (std::size_t k = 0; k < samples; ++k) {
      out.partner_position.push_back(curve.position(time(k)));
      out.partner_velocity.push_back(curve.velocity(time(k)));
    }
  } else if (const auto* force = std::get_if<ForceSignalSpec>(&spec.partner.kind)) {
    ForceSignalSpec f = *force;
    if (context.seed_override) f.seed = *context.seed_override;
    const ForceSignal signal(f);
    out.partner = PartnerKind::force;
    out.partner_force.reserve(samples);
    for (std::size_t k = 0; k < samples; ++k) out.partner_force.push_back(signal.force(time(k)));
  } else {
    out.partner = PartnerKind::none;
  }
  return out;
}

}  // namespace imp::gen
