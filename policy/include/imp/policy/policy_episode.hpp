#pragma once
// One policy evaluated on one episode: weights -> impedance (per episode, or per control step
// for state-dependent policies) -> episode -> objective value. The one function that both
// the in-process learner and the episode workers use, so their results are bit-identical.

#include "imp/generator/sampled_trajectory.hpp"
#include "imp/policy/policy.hpp"
#include "imp/policy/policy_file.hpp"
#include "imp/physics/episode.hpp"

#include <functional>
#include <vector>

namespace imp::policy {

struct PolicyEvaluation {
  double value = 0.0;  ///< the objective (NaN if the episode failed)
  physics::EpisodeResult episode;
};

PolicyEvaluation evaluate_policy(physics::EpisodeRunner& runner,
                                 const gen::SampledTrajectory& trajectory, const Policy& policy,
                                 const physics::Impedance& base, const ObjectiveSpec& objective,
                                 const std::vector<double>& weights, bool record,
                                 std::function<bool()> keep_going = {});

}  // namespace imp::policy
