#pragma once
// The impedance an episode evaluates: the controller parameters of the learner arm's joints.
// The paper's first hypothesis learns the PID gains, its second the motors' maximum impulse.

#include "imp/common/json_config.hpp"
#include "imp/physics/scene.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace imp::physics {

struct JointImpedance {
  double kp = 0.0;           ///< units as JointActuation::kp (depend on the joint's mode)
  double ki = 0.0;
  double kd = 0.0;
  double max_impulse = 0.0;  ///< N m s per physics step (velocity_motor joints only)
};

struct Impedance {
  std::vector<JointImpedance> joints;  ///< one per learner-arm joint, in joint order
};

/// The learner arm's gains as the scene gives them.
Impedance scene_impedance(const Scene& scene);

/// Empty when `imp` fits `joints` joints with finite, non-negative values; otherwise why not.
std::string check_impedance(const Impedance& imp, std::size_t joints);

/// Reads {"kp": [..], "ki": [..], "kd": [..], "max_impulse": [..]} (each optional, one value per
/// learner joint); missing entries keep `base`'s values.
Impedance parse_impedance(const config::Node& node, const Impedance& base);

}  // namespace imp::physics
