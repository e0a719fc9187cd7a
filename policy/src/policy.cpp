#include "imp/policy/policy.hpp"

#include <cmath>
#include <stdexcept>

namespace imp::policy {

const char* to_string(ImpedanceParam p) {
  switch (p) {
    case ImpedanceParam::kp: return "kp";
    case ImpedanceParam::ki: return "ki";
    case ImpedanceParam::kd: return "kd";
    case ImpedanceParam::max_impulse: return "max_impulse";
  }
  return "?";
}

const char* to_string(Feature f) {
  switch (f) {
    case Feature::joint_error: return "joint_error";
    case Feature::joint_velocity: return "joint_velocity";
    case Feature::interaction_force: return "interaction_force";
    case Feature::spring_energy: return "spring_energy";
    case Feature::partner_frequency: return "partner_frequency";
    case Feature::partner_phase: return "partner_phase";
  }
  return "?";
}

namespace {

std::size_t feature_size(Feature f, std::size_t joints) {
  switch (f) {
    case Feature::joint_error:
    case Feature::joint_velocity: return joints;
    case Feature::interaction_force: return 3;
    case Feature::spring_energy:
    case Feature::partner_frequency: return 1;
    case Feature::partner_phase: return 2;
  }
  return 0;
}

std::vector<std::size_t> layer_sizes(const PolicySpec& spec, std::size_t inputs) {
  std::vector<std::size_t> layers{inputs};
  layers.insert(layers.end(), spec.hidden.begin(), spec.hidden.end());
  layers.push_back(spec.outputs.size());
  return layers;
}

std::size_t total_inputs(const PolicySpec& spec, std::size_t joints) {
  std::size_t n = 0;
  for (Feature f : spec.inputs) n += feature_size(f, joints);
  return n;
}

}  // namespace

Policy::Policy(PolicySpec spec, std::size_t joints)
    : spec_(std::move(spec)),
      joints_(joints),
      network_(layer_sizes(spec_, total_inputs(spec_, joints)), Activation::tanh01) {
  if (spec_.outputs.empty()) throw std::invalid_argument("policy: no outputs");
  for (const OutputMapping& o : spec_.outputs) {
    if (o.joint >= joints) throw std::invalid_argument("policy: output joint out of range");
    if (!(o.lower <= o.upper) ||
        (o.log_scale && !(o.lower > 0.0 && std::isfinite(o.upper / o.lower)))) {
      throw std::invalid_argument("policy: bad output range");
    }
  }
  zero_inputs_.assign(network_.input_count(), 0.0);
}

std::size_t Policy::input_size() const { return network_.input_count(); }

std::vector<double> Policy::features(const physics::StepObservation& obs,
                                     FeatureState& state) const {
  state.oscillation.observe(obs.time, obs.interaction_force, *obs.qd);
  std::vector<double> in;
  in.reserve(input_size());
  for (Feature f : spec_.inputs) {
    switch (f) {
      case Feature::joint_error:
        for (std::size_t j = 0; j < joints_; ++j) in.push_back((*obs.q_target)[j] - (*obs.q)[j]);
        break;
      case Feature::joint_velocity:
        for (std::size_t j = 0; j < joints_; ++j) in.push_back((*obs.qd)[j]);
        break;
      case Feature::interaction_force:
        for (int k = 0; k < 3; ++k) in.push_back(obs.interaction_force[k] / 100.0);
        break;
      case Feature::spring_energy: in.push_back(obs.spring_energy / 100.0); break;
      case Feature::partner_frequency: in.push_back(state.oscillation.frequency()); break;
      case Feature::partner_phase:
        in.push_back(std::sin(state.oscillation.phase()));
        in.push_back(std::cos(state.oscillation.phase()));
        break;
    }
  }
  return in;
}

void Policy::write_impedance(const std::vector<double>& weights, const std::vector<double>& inputs,
                             physics::Impedance& imp) const {
  thread_local std::vector<double> y;
  network_.forward(weights, inputs, y);
  for (std::size_t k = 0; k < spec_.outputs.size(); ++k) {
    const OutputMapping& o = spec_.outputs[k];
    const double value = o.log_scale ? o.lower * std::pow(o.upper / o.lower, y[k])
                                     : o.lower + y[k] * (o.upper - o.lower);
    physics::JointImpedance& j = imp.joints.at(o.joint);
    switch (o.param) {
      case ImpedanceParam::kp: j.kp = value; break;
      case ImpedanceParam::ki: j.ki = value; break;
      case ImpedanceParam::kd: j.kd = value; break;
      case ImpedanceParam::max_impulse: j.max_impulse = value; break;
    }
  }
}

void Policy::write_impedance(const std::vector<double>& weights, physics::Impedance& imp) const {
  write_impedance(weights, zero_inputs_, imp);
}

physics::Impedance Policy::impedance(const std::vector<double>& weights,
                                     const std::vector<double>& inputs,
                                     const physics::Impedance& base) const {
  physics::Impedance imp = base;
  write_impedance(weights, inputs, imp);
  return imp;
}

physics::Impedance Policy::impedance(const std::vector<double>& weights,
                                     const physics::Impedance& base) const {
  return impedance(weights, zero_inputs_, base);
}

}  // namespace imp::policy
