#include "imp/physics/impedance.hpp"

#include <cmath>

namespace imp::physics {

Impedance scene_impedance(const Scene& scene) {
  Impedance imp;
  for (const JointSpec& j : scene.learner().joints) {
    imp.joints.push_back({j.actuation.kp, j.actuation.ki, j.actuation.kd, j.actuation.max_impulse});
  }
  return imp;
}

std::string check_impedance(const Impedance& imp, std::size_t joints) {
  if (imp.joints.size() != joints) {
    return "impedance has " + std::to_string(imp.joints.size()) + " joints, the learner arm " +
           std::to_string(joints);
  }
  for (std::size_t i = 0; i < joints; ++i) {
    const JointImpedance& j = imp.joints[i];
    const double values[4] = {j.kp, j.ki, j.kd, j.max_impulse};
    const char* names[4] = {"kp", "ki", "kd", "max_impulse"};
    for (int k = 0; k < 4; ++k) {
      if (!std::isfinite(values[k]) || values[k] < 0.0) {
        return std::string(names[k]) + " of joint " + std::to_string(i) +
               " must be finite and >= 0, got " + std::to_string(values[k]);
      }
    }
  }
  return {};
}

Impedance parse_impedance(const config::Node& node, const Impedance& base) {
  node.expect_keys({"kp", "ki", "kd", "max_impulse"});
  Impedance imp = base;
  const std::size_t n = base.joints.size();
  auto read = [&](const char* key, double JointImpedance::*field) {
    auto entry = node.find(key);
    if (!entry) return;
    const std::vector<double> values = entry->as_numbers(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (values[i] < 0.0) (*entry)[i].fail("a value >= 0");
      imp.joints[i].*field = values[i];
    }
  };
  read("kp", &JointImpedance::kp);
  read("ki", &JointImpedance::ki);
  read("kd", &JointImpedance::kd);
  read("max_impulse", &JointImpedance::max_impulse);
  return imp;
}

}  // namespace imp::physics
