#include "imp/physics/scene.hpp"

#include <stdexcept>

namespace imp::physics {

std::size_t Scene::learner_index() const {
  for (std::size_t i = 0; i < arms.size(); ++i) {
    if (arms[i].role == ArmRole::learner) return i;
  }
  throw std::logic_error("scene '" + name + "' has no learner arm");
}

std::size_t Scene::teacher_index() const {
  for (std::size_t i = 0; i < arms.size(); ++i) {
    if (arms[i].role == ArmRole::teacher) return i;
  }
  return arms.size();
}

ArmSpec paper_arm() {
  // Gains: chosen so that the arm tracks the default random trajectory with an RMSE of a few
  // hundredths of a radian against gravity and the configuration-1 spring, and so that the
  // discrete servo loop (PID at the physics rate, 240 Hz) is well damped for the smallest
  // inertia it drives. The derivation and the measurements are in docs/scene-file.md.
  ArmSpec arm;
  arm.name = "arm";
  const double lengths[3] = {6.0, 6.0, 3.0};
  const double kp[3] = {28000.0, 7000.0, 3000.0};
  const double kd[3] = {2000.0, 400.0, 70.0};
  const double ki[3] = {28000.0, 7000.0, 3000.0};
  const double torque_limit[3] = {2000.0, 1000.0, 500.0};
  for (int i = 0; i < 3; ++i) {
    LinkSpec link;
    link.name = "L" + std::to_string(i);
    link.length = lengths[i];
    arm.links.push_back(link);

    JointSpec joint;
    joint.name = "J" + std::to_string(i);
    joint.actuation.mode = ActuationMode::torque_pid;
    joint.actuation.kp = kp[i];
    joint.actuation.ki = ki[i];
    joint.actuation.kd = kd[i];
    joint.actuation.torque_limit = torque_limit[i];
    arm.joints.push_back(joint);
  }
  return arm;
}

Scene default_scene() {
  Scene scene;
  scene.arms.push_back(paper_arm());
  return scene;
}

const char* to_string(ActuationMode mode) {
  switch (mode) {
    case ActuationMode::none: return "none";
    case ActuationMode::torque_pid: return "torque_pid";
    case ActuationMode::velocity_motor: return "velocity_motor";
  }
  return "?";
}

const char* to_string(PartnerType type) {
  switch (type) {
    case PartnerType::none: return "none";
    case PartnerType::spring_to_path: return "spring_to_path";
    case PartnerType::force: return "force";
    case PartnerType::arm_coupling: return "arm_coupling";
  }
  return "?";
}

}  // namespace imp::physics
