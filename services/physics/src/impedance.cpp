#include "imp/physics/impedance.hpp"

#include "imp/common/input_limits.hpp"

#include <cmath>
#include <cstdio>

namespace imp::physics {
namespace {

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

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
      // Bounded above too: kp 1e308 gave status ok with NaN energies.
      if (!std::isfinite(values[k]) || values[k] < 0.0 || values[k] > limits::kMaxGain) {
        return std::string(names[k]) + " of joint " + std::to_string(i) +
               " must be in [0, 1e9], got " + short_number(values[k]);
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
      if (values[i] < 0.0 || values[i] > limits::kMaxGain) (*entry)[i].fail("a value in [0, 1e9]");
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
