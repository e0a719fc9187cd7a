#include "imp/policy/policy_episode.hpp"

namespace imp::policy {

PolicyEvaluation evaluate_policy(physics::EpisodeRunner& runner,
                                 const gen::SampledTrajectory& trajectory, const Policy& policy,
                                 const physics::Impedance& base, const ObjectiveSpec& objective,
                                 const std::vector<double>& weights, bool record,
                                 std::function<bool()> keep_going) {
  physics::EpisodeOptions options;
  options.record = record;
  options.keep_going = std::move(keep_going);
  FeatureState state;  // this episode's estimates
  if (policy.state_dependent()) {
    options.on_step = [&](const physics::StepObservation& obs, physics::Impedance& imp) {
      imp = policy.impedance(weights, policy.features(obs, state), base);
    };
  }
  PolicyEvaluation out;
  out.episode = runner.run(trajectory, policy.impedance(weights, base), options);
  out.value = objective_value(objective, out.episode.summary);
  return out;
}

}  // namespace imp::policy
