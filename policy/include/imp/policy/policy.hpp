#pragma once
// Policy: the network's weights -> the learner arm's impedance.
//
// Outputs are in [0, 1] ((tanh + 1) / 2) and map to per-joint ranges of the parameters an
// experiment learns (kp, ki, kd, max_impulse), linearly or logarithmically. Parameters that
// no output names keep the scene's values. Inputs: none (only the bias: one impedance per
// episode, the paper's set-up) or per-step features evaluated in the control loop
// (state-dependent impedance).

#include "imp/policy/network.hpp"
#include "imp/policy/oscillation_estimator.hpp"
#include "imp/physics/episode.hpp"
#include "imp/physics/impedance.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace imp::policy {

enum class ImpedanceParam { kp, ki, kd, max_impulse };
const char* to_string(ImpedanceParam p);

/// One network output: which parameter of which joint, and its range.
struct OutputMapping {
  ImpedanceParam param = ImpedanceParam::kp;
  std::size_t joint = 0;
  double lower = 0.0;
  double upper = 1.0;
  bool log_scale = false;  ///< value = lower * (upper / lower)^y instead of lower + y (upper - lower)
};

/// Per-step inputs, each scaled to order 1 by a fixed, documented unit.
enum class Feature {
  joint_error,        ///< target - q per learner joint, in rad
  joint_velocity,     ///< qd per learner joint, in rad/s
  interaction_force,  ///< force on the end effector, x y z, in units of 100 N
  spring_energy,      ///< interaction spring's elastic energy, in units of 100 J
  partner_frequency,  ///< causal estimate of the partner's frequency, in Hz (0 until known)
  partner_phase       ///< sin and cos of the causal estimate of the partner's phase
};

/// What stateful features remember within one episode (a fresh one per episode).
struct FeatureState {
  OscillationEstimator oscillation;
};
const char* to_string(Feature f);

struct PolicySpec {
  std::vector<Feature> inputs;      ///< empty: bias only
  std::vector<std::size_t> hidden;  ///< hidden layer sizes (may be empty)
  std::vector<OutputMapping> outputs;
  double weight_bound = 5.0;  ///< every weight in [-weight_bound, weight_bound]
};

class Policy {
 public:
  /// `joints`: the learner arm's joint count (features and mapping indices are checked).
  Policy(PolicySpec spec, std::size_t joints);

  const PolicySpec& spec() const { return spec_; }
  const FeedForwardNetwork& network() const { return network_; }
  std::size_t weight_count() const { return network_.weight_count(); }
  bool state_dependent() const { return !spec_.inputs.empty(); }

  /// Feature vector for one control step; `state` carries the estimates between steps.
  std::vector<double> features(const physics::StepObservation& obs, FeatureState& state) const;
  /// `base` with the mapped outputs of net(weights, inputs) written in.
  physics::Impedance impedance(const std::vector<double>& weights,
                               const std::vector<double>& inputs,
                               const physics::Impedance& base) const;
  /// The bias-only impedance (inputs all zero), for reports.
  physics::Impedance impedance(const std::vector<double>& weights,
                               const physics::Impedance& base) const;
  /// Writes the mapped outputs of net(weights, inputs) into `imp` (a copy of the base: a
  /// joint per arm joint), leaving the rest as it is. Allocates nothing once the calling
  /// thread has run it: a learner writes the bias-only impedance into every row of
  /// evaluations.csv, and three allocations a row were a twentieth of its CPU.
  void write_impedance(const std::vector<double>& weights, const std::vector<double>& inputs,
                       physics::Impedance& imp) const;
  /// The same with every input 0 (the bias-only impedance).
  void write_impedance(const std::vector<double>& weights, physics::Impedance& imp) const;

 private:
  std::size_t input_size() const;
  PolicySpec spec_;
  std::size_t joints_;
  FeedForwardNetwork network_;
  std::vector<double> zero_inputs_;  ///< input_size() zeros
};

}  // namespace imp::policy
