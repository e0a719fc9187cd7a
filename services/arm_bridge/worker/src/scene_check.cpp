#include "imp/arm_bridge/hardware_episodes.hpp"

#include <cmath>
#include <sstream>

namespace imp::arm_bridge {
namespace {

bool close(double a, double b, double rel) {
  return std::fabs(a - b) <= rel * std::max({std::fabs(a), std::fabs(b), 1e-12});
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::string check_scene(const physics::Scene& scene, const physics::Scene& arm,
                        const BridgeConfig& config, double tol) {
  const std::string who = "scene '" + scene.name + "' on the arm '" + config.arm_id + "': ";
  if (scene.arms.size() != 1) {
    return who + "it has " + std::to_string(scene.arms.size()) +
           " arms; the hardware is one arm (no teacher arm)";
  }
  if (scene.partner.type != physics::PartnerType::none) {
    return who + "partner '" + physics::to_string(scene.partner.type) +
           "' cannot be rendered on the hardware (nothing applies its force); use partner none";
  }
  const physics::ArmSpec& s = scene.learner();
  const physics::ArmSpec& a = arm.learner();
  if (s.joints.size() != config.joints.size() || s.joints.size() != a.joints.size()) {
    return who + "it has " + std::to_string(s.joints.size()) + " learner joints, the arm has " +
           std::to_string(config.joints.size());
  }
  if (!close(s.base_height, a.base_height, tol)) {
    return who + "pedestal height " + num(s.base_height) + " m, the arm's is " + num(a.base_height) + " m";
  }
  for (std::size_t i = 0; i < s.links.size(); ++i) {
    if (!close(s.links[i].length, a.links[i].length, tol) || !close(s.links[i].mass, a.links[i].mass, tol)) {
      return who + "link " + s.links[i].name + " is " + num(s.links[i].length) + " m, " +
             num(s.links[i].mass) + " kg; the arm's is " + num(a.links[i].length) + " m, " +
             num(a.links[i].mass) + " kg";
    }
  }
  if ((scene.gravity - arm.gravity).norm() > tol * arm.gravity.norm()) {
    return who + "its gravity differs from the arm's";
  }
  if (!close(scene.timing.control_period, config.period_s(), 1e-9)) {
    return who + "control period " + num(scene.timing.control_period) + " s, the bridge runs at " +
           num(config.period_s()) + " s";
  }
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    const physics::JointSpec& js = s.joints[j];
    const JointConfig& jc = config.joints[j];
    if (js.actuation.mode != physics::ActuationMode::torque_pid) {
      return who + "joint " + js.name + " is " + physics::to_string(js.actuation.mode) +
             "; the bridge's impedance is a joint torque PD (torque_pid)";
    }
    if (js.actuation.ki != 0.0) {
      return who + "joint " + js.name + " has ki " + num(js.actuation.ki) +
             "; the bridge's impedance has no integrator (ki must be 0)";
    }
    const double lo = jc.min_rad + config.position_margin, hi = jc.max_rad - config.position_margin;
    if (js.initial < lo || js.initial > hi) {
      return who + "joint " + js.name + " starts at " + num(js.initial) + " rad, outside the arm's " +
             num(lo) + ".." + num(hi) + " rad (limits less their margin)";
    }
  }
  return "";
}

}  // namespace imp::arm_bridge
