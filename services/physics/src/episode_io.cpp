#include "imp/physics/episode_io.hpp"

#include <cstdio>
#include <string>
#include <utility>

namespace imp::physics {
namespace {

// Shortest text that reads back as the same double.
std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

gen::SamplingContext sampling_context(const Scene& scene, std::optional<std::uint64_t> seed) {
  const ArmSpec* driven = &scene.learner();
  for (const ArmSpec& arm : scene.arms) {
    if (arm.targets == TargetSource::trajectory) {
      driven = &arm;
      break;
    }
  }
  gen::SamplingContext ctx;
  ctx.control_period = scene.timing.control_period;
  ctx.steps = scene.timing.steps;
  for (const JointSpec& j : driven->joints) {
    ctx.start.push_back(j.initial);
    ctx.lower.push_back(j.lower);
    ctx.upper.push_back(j.upper);
  }
  ctx.seed_override = seed;
  return ctx;
}

nlohmann::json summary_to_json(const EpisodeSummary& s) {
  nlohmann::json j = {{"status", to_string(s.status)},
                      {"steps_completed", s.steps_completed},
                      {"mean_elastic_energy", s.mean_elastic_energy},
                      {"mean_spring_energy", s.mean_spring_energy},
                      {"mean_joint_spring_energy", s.mean_joint_spring_energy},
                      {"tracking_rmse", s.tracking_rmse},
                      {"energy_transferred", s.energy_transferred},
                      {"peak_torque", s.peak_torque},
                      {"limit_hits", s.limit_hits}};
  if (!s.reason.empty()) j["reason"] = s.reason;
  return j;
}

void write_record_csv(std::ostream& out, const EpisodeRecord& record) {
  // Each column's unit ends its name (docs/conventions.md): "q.arm.J0_rad", "power_W".
  out << "time_s";
  for (const auto& [field, unit] : {std::pair{"q_target", "rad"}, std::pair{"q", "rad"},
                                    std::pair{"qd", "rad_per_s"}, std::pair{"torque", "Nm"}}) {
    for (const auto& name : record.joint_names) out << ',' << field << '.' << name << '_' << unit;
  }
  out << ",force_x_N,force_y_N,force_z_N,spring_elongation_m,spring_energy_J,"
         "joint_spring_energy_J,power_W,energy_transferred_J\n";
  for (const StepRecord& r : record.steps) {
    out << exact(r.time);
    for (const auto* column : {&r.q_target, &r.q, &r.qd, &r.torque}) {
      for (double v : *column) out << ',' << exact(v);
    }
    for (int i = 0; i < 3; ++i) out << ',' << exact(r.interaction_force[i]);
    out << ',' << exact(r.spring_elongation) << ',' << exact(r.spring_energy) << ','
        << exact(r.joint_spring_energy) << ',' << exact(r.power) << ','
        << exact(r.energy_transferred) << '\n';
  }
}

}  // namespace imp::physics
