#pragma once
// The trajectory spec: a JSON description of what drives one episode (the arm's joint targets
// and the partner's motion or force), and the function that samples it at the control rate.
//
// JSON form (every key is documented in docs/trajectory-spec.md):
//   { "joints":  { "type": "hold" }
//              | { "type": "random_interpolated", "seed": 7, "waypoints": 6, "margin": 0.2,
//                  "max_velocity": 1.0, "max_acceleration": 4.0 },
//     "partner": { "type": "none" }
//              | { "type": "lemniscate", "shape": "bernoulli"|"gerono", "centre": [x,y,z],
//                  "size": 2.0, "plane": "xz", "period": 6.0, "phase": 0.0 }
//              | { "type": "force", "signal": "step"|"sine"|"chirp"|"multisine"|"prbs",
//                  "amplitude": 5.0, "direction": [1,0,0], ...signal parameters } }

#include "imp/common/json_config.hpp"
#include "imp/generator/force_signal.hpp"
#include "imp/generator/lemniscate.hpp"
#include "imp/generator/random_trajectory.hpp"
#include "imp/generator/sampled_trajectory.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace imp::gen {

/// Joint targets that stay at the start posture (configuration 2's fixed posture).
struct HoldSpec {};

struct JointTargetsSpec {
  std::variant<HoldSpec, RandomTrajectorySpec> kind = HoldSpec{};
};

struct NoPartnerSpec {};

struct PartnerSpec {
  std::variant<NoPartnerSpec, LemniscateSpec, ForceSignalSpec> kind = NoPartnerSpec{};
};

struct TrajectorySpec {
  JointTargetsSpec joints;
  PartnerSpec partner;
};

/// Reads and validates a trajectory spec; errors name the file and JSON path.
TrajectorySpec parse_trajectory_spec(const config::Node& node);
TrajectorySpec load_trajectory_spec(const std::string& path);

/// What the sampler needs to know of the scene: timing and the driven arm's joints.
struct SamplingContext {
  double control_period = 1.0 / 60.0;  ///< s
  std::size_t steps = 360;
  std::vector<double> start;  ///< rad, the arm's initial joint angles (targets begin here)
  std::vector<double> lower;  ///< rad, joint lower limits
  std::vector<double> upper;  ///< rad, joint upper limits
  /// Replaces the seeds in the spec when set (`imp episode --seed`).
  std::optional<std::uint64_t> seed_override;
};

/// Samples the spec: steps + 1 samples at t_k = k * control_period. Throws
/// std::invalid_argument if the context is inconsistent (sizes, start outside the limits).
SampledTrajectory sample_trajectory(const TrajectorySpec& spec, const SamplingContext& context);

}  // namespace imp::gen
