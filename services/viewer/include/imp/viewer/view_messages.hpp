#pragma once
// The JSON the viewer publishes on its own channels, for its page and for Foxglove (encoding
// "json", each with a JSON Schema):
//   imp/viewer/scene  what to draw: the arms' geometry, the partner, the partner's path
//   imp/viewer/arm    one live state with what the page needs to draw it: joint positions
//                     (world, m), end effector, mechanical energy
//   imp/viewer/partner one imp/arm/partner sample: the partner body, the spring's ends and
//                     force, the path point (the page draws the body, the spring, the traces)
// Doubles are written with round-trip precision, so a reader gets the bits the arm published.

#include "imp/physics/scene.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace imp::viewer {

/// imp/arm/state's fields, without the DDS type (main converts).
struct ArmStateView {
  std::string arm_id;
  std::uint64_t sequence_number = 0;
  std::int64_t time_ns = 0;
  std::uint64_t cycle = 0;
  int mode = 0;
  int lifecycle = 0;
  bool torque_enabled = false;
  std::vector<double> q, qd, effort, q_target, force;
  std::uint32_t fault_flags = 0;
};

/// imp/arm/partner's fields, without the DDS type.
struct PartnerStateView {
  std::string arm_id;
  std::uint64_t sequence_number = 0;
  std::int64_t time_ns = 0;
  double sim_time = 0.0;
  int kind = 0;
  std::vector<double> position, velocity, path, anchor, force;
  double spring_energy = 0.0;
};

/// `path`: the partner path's points (m, world), empty when none is known.
std::string scene_message(const physics::Scene& scene, const std::vector<Eigen::Vector3d>& path);

/// The state of the scene's learner arm, with its drawing. A state that does not fit the scene
/// (another joint count, non-finite values) is still sent, with empty points, no energy and
/// `error` saying why, so that a page shows the problem instead of a frozen arm.
std::string arm_message(const physics::Scene& scene, const ArmStateView& state);

/// The partner sample for the page. One whose vectors do not hold 3 finite values each is
/// still sent, with `error` saying which, and the page draws no partner for it.
std::string partner_message(const PartnerStateView& state);

extern const char* const scene_schema;  ///< JSON Schema of imp/viewer/scene
extern const char* const arm_schema;    ///< JSON Schema of imp/viewer/arm
extern const char* const partner_schema;  ///< JSON Schema of imp/viewer/partner

}  // namespace imp::viewer
