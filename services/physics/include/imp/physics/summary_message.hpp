#pragma once
// Episode summaries to and from their IDL struct (imp/episode/result). Only the services'
// DDS glue includes this; the physics library itself knows nothing of DDS.

#include "imp/physics/episode.hpp"

#include <imp/msg/imp.h>

namespace imp::physics {

inline imp::msg::EpisodeSummary to_message(const EpisodeSummary& s) {
  imp::msg::EpisodeSummary m;
  m.status(static_cast<std::uint8_t>(s.status));
  m.reason(s.reason.substr(0, 4096));  // the contract's bound (idl/imp.idl)
  m.steps_completed(static_cast<std::uint32_t>(s.steps_completed));
  m.mean_spring_energy(s.mean_spring_energy);
  m.mean_joint_spring_energy(s.mean_joint_spring_energy);
  m.mean_elastic_energy(s.mean_elastic_energy);
  m.tracking_rmse(s.tracking_rmse);
  m.energy_transferred(s.energy_transferred);
  m.peak_torque(s.peak_torque);
  m.limit_hits(static_cast<std::uint32_t>(s.limit_hits));
  return m;
}

/// A status out of range reads as invalid_input with a reason saying so (never a crash).
inline EpisodeSummary from_message(const imp::msg::EpisodeSummary& m) {
  EpisodeSummary s;
  if (m.status() > static_cast<std::uint8_t>(EpisodeStatus::diverged)) {
    s.status = EpisodeStatus::invalid_input;
    s.reason = "summary status " + std::to_string(m.status()) + " out of range";
    return s;
  }
  s.status = static_cast<EpisodeStatus>(m.status());
  s.reason = m.reason();
  s.steps_completed = m.steps_completed();
  s.mean_spring_energy = m.mean_spring_energy();
  s.mean_joint_spring_energy = m.mean_joint_spring_energy();
  s.mean_elastic_energy = m.mean_elastic_energy();
  s.tracking_rmse = m.tracking_rmse();
  s.energy_transferred = m.energy_transferred();
  s.peak_torque = m.peak_torque();
  s.limit_hits = m.limit_hits();
  return s;
}

}  // namespace imp::physics
