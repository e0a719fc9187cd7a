#pragma once
// Sampled trajectories to and from their IDL message (imp/trajectory). Only the services'
// DDS glue includes this; the generator library itself knows nothing of DDS.

#include "imp/generator/sampled_trajectory.hpp"

#include <imp/msg/imp.h>

#include <stdexcept>
#include <string>

namespace imp::gen {

inline std::vector<double> flatten(const std::vector<Eigen::Vector3d>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto& p : v) out.insert(out.end(), {p.x(), p.y(), p.z()});
  return out;
}

inline std::vector<Eigen::Vector3d> unflatten(const std::vector<double>& v) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i + 2 < v.size(); i += 3) out.emplace_back(v[i], v[i + 1], v[i + 2]);
  return out;
}

inline imp::msg::Trajectory to_message(const std::string& id, const SampledTrajectory& t) {
  imp::msg::Trajectory m;
  m.trajectory_id(id);
  m.control_period(t.control_period);
  m.steps(static_cast<std::uint32_t>(t.steps));
  m.joints(static_cast<std::uint32_t>(t.joints));
  m.q_target(t.q_target);
  m.qd_target(t.qd_target);
  m.partner(static_cast<std::uint8_t>(t.partner));
  m.partner_position(flatten(t.partner_position));
  m.partner_velocity(flatten(t.partner_velocity));
  m.partner_force(flatten(t.partner_force));
  return m;
}

/// Throws std::invalid_argument when the arrays do not have the sizes the header states.
inline SampledTrajectory from_message(const imp::msg::Trajectory& m) {
  SampledTrajectory t;
  t.control_period = m.control_period();
  t.steps = m.steps();
  t.joints = m.joints();
  t.q_target = m.q_target();
  t.qd_target = m.qd_target();
  if (m.partner() > 2) throw std::invalid_argument("trajectory: partner kind out of range");
  t.partner = static_cast<PartnerKind>(m.partner());
  t.partner_position = unflatten(m.partner_position());
  t.partner_velocity = unflatten(m.partner_velocity());
  t.partner_force = unflatten(m.partner_force());
  const std::size_t samples = t.steps + 1;
  if (t.q_target.size() != samples * t.joints || t.qd_target.size() != samples * t.joints) {
    throw std::invalid_argument("trajectory: target arrays do not hold (steps + 1) x joints");
  }
  return t;
}

}  // namespace imp::gen
