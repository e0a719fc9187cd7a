#pragma once
// Glue between the generator, the runner and files: sampling a trajectory spec for a scene,
// the summary as JSON, the per-step record as CSV.

#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode.hpp"
#include "imp/physics/scene.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <ostream>

namespace imp::physics {

/// The sampler's view of the scene: its timing and the arm that follows the trajectory
/// (the first arm with targets "trajectory", else the learner).
gen::SamplingContext sampling_context(const Scene& scene,
                                      std::optional<std::uint64_t> seed = std::nullopt);

nlohmann::json summary_to_json(const EpisodeSummary& summary);

/// Header row then one row per control step; columns named after the record's fields and
/// joints, each ending in its SI unit ("time_s", "q.arm.J0_rad", "qd.arm.J0_rad_per_s",
/// "torque.arm.J0_Nm", "spring_energy_J"; docs/conventions.md), full double precision
/// (round-trips exactly).
void write_record_csv(std::ostream& out, const EpisodeRecord& record);

}  // namespace imp::physics
