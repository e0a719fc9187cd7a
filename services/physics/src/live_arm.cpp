#include "imp/physics/live_arm.hpp"

#include "imp/arm_bridge/servo_gains.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace imp::physics {

namespace ab = imp::arm_bridge;

LiveArm::LiveArm(const Scene& scene, LiveArmOptions options)
    : scene_(scene), options_(options), arm_(scene.learner_index()) {
  if (!(options_.control_period > 0) || !(options_.physics_dt > 0) ||
      options_.physics_dt > options_.control_period) {
    throw std::invalid_argument("live arm: need 0 < physics_dt <= control_period");
  }
  // The scene's own actuation is not used: the servos (this class) drive the joints.
  for (auto& arm : scene_.arms) {
    for (auto& j : arm.joints) j.actuation.mode = ActuationMode::none;
  }
  scene_.partner.type = PartnerType::none;  // no sampled path to attach a partner to, live
  world_ = std::make_unique<PhysicsWorld>(scene_);
  n_ = world_->joint_count(arm_);
  substeps_ = static_cast<std::size_t>(std::llround(options_.control_period / options_.physics_dt));
  if (substeps_ == 0) substeps_ = 1;
  goals_.resize(n_);
  current_.assign(n_, 0.0);
  hw_error_.assign(n_, 0);
}

LiveArm::~LiveArm() = default;

std::string LiveArm::configure(const ab::DriverSetup& setup) {
  if (setup.current_limit_a.size() != n_ || setup.min_position_rad.size() != n_ ||
      setup.max_position_rad.size() != n_) {
    return "the setup is for " + std::to_string(setup.current_limit_a.size()) +
           " joints, the scene's arm has " + std::to_string(n_);
  }
  torque_ = false;
  setup_ = setup;
  configured_ = true;
  return "";
}

std::string LiveArm::set_torque(bool on) {
  if (!configured_) return "not configured";
  torque_ = on;
  return "";
}

std::string LiveArm::write(const std::vector<ab::JointGoal>& goals) {
  if (goals.size() != n_) return "wrong goal count";
  goals_ = goals;
  return "";
}

void LiveArm::raise_hardware_error(std::size_t joint, std::uint8_t bits) {
  hw_error_.at(joint) |= bits;
}

double LiveArm::joint_torque(std::size_t j, double q, double qd) const {
  if (!torque_ || hw_error_[j] != 0) return 0.0;
  const double limit = setup_.current_limit_a[j];
  double amps = 0.0;
  if (setup_.mode == ab::DriveMode::host_torque) {
    amps = std::clamp(goals_[j].current_a, -limit, limit);
  } else {
    const double e = (goals_[j].position_rad - q) * ab::kTicksPerRad;
    const double de = -qd * ab::kTicksPerRad * ab::kServoTickS;
    double units = goals_[j].position_p_tbl / 128.0 * e + goals_[j].position_d_tbl / 16.0 * de;
    const double cap = std::min(std::abs(goals_[j].current_a), limit) / ab::kAmpsPerCurrentUnit;
    units = std::clamp(units, -cap, cap);
    amps = units * ab::kAmpsPerCurrentUnit;
  }
  return amps;
}

ab::ArmReading LiveArm::read() {
  ab::ArmReading r;
  if (!configured_) {
    r.error = "not configured";
    return r;
  }
  for (std::size_t s = 0; s < substeps_; ++s) {
    for (std::size_t j = 0; j < n_; ++j) {
      current_[j] = joint_torque(j, world_->q(arm_, j), world_->qd(arm_, j));
      world_->add_joint_torque(arm_, j, options_.torque_constant * current_[j]);
    }
    world_->step(options_.physics_dt);
    time_ += options_.physics_dt;
  }
  r.ok = true;
  r.joints.resize(n_);
  for (std::size_t j = 0; j < n_; ++j) {
    r.joints[j].position_rad = world_->q(arm_, j);
    r.joints[j].velocity_rad_s = world_->qd(arm_, j);
    r.joints[j].current_a = current_[j];
    r.joints[j].hardware_error = hw_error_[j];
    r.joints[j].torque_enabled = torque_ && hw_error_[j] == 0;
  }
  return r;
}

}  // namespace imp::physics
