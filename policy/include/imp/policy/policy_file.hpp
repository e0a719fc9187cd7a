#pragma once
// The policy and objective parts of an experiment file, shared by the learner (which reads
// experiment files) and the episode workers (which receive them in requests).

#include "imp/common/json_config.hpp"
#include "imp/policy/goal.hpp"
#include "imp/policy/policy.hpp"
#include "imp/physics/episode.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>

namespace imp::policy {

enum class ObjectiveKind {
  mean_elastic_energy,  ///< the paper's: mean of spring + joint virtual-spring energy (J)
  mean_spring_energy,   ///< the interaction spring's alone (J)
  energy_transferred,   ///< net work of the partner on the arm through the end effector (J)
  tracking_error        ///< mean over joints of the tracking RMSE (rad)
};

struct ObjectiveSpec {
  ObjectiveKind kind = ObjectiveKind::mean_elastic_energy;
  Goal goal = Goal::maximize;
};

/// The objective of a finished episode; NaN (the optimizer's worst) unless its status is ok.
double objective_value(const ObjectiveSpec& objective, const physics::EpisodeSummary& summary);
const char* to_string(ObjectiveKind kind);

/// `joints`: the learner arm's joint count. Errors: config::ConfigError with file and path.
PolicySpec parse_policy(const config::Node& node, std::size_t joints);
ObjectiveSpec parse_objective(const config::Node& node);
nlohmann::json policy_to_json(const PolicySpec& policy);
nlohmann::json objective_to_json(const ObjectiveSpec& objective);

}  // namespace imp::policy
