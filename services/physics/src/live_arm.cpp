#include "imp/physics/live_arm.hpp"

#include "imp/arm_bridge/servo_gains.hpp"
#include "imp/physics/interaction.hpp"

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
  if (options_.partner_path) {
    if (scene_.partner.type != PartnerType::spring_to_path) {
      throw std::invalid_argument(std::string("live arm: a partner path needs the scene's partner "
                                              "to be spring_to_path, it is ") +
                                  to_string(scene_.partner.type));
    }
    has_partner_ = true;
    has_body_ = scene_.partner.body.mass > 0.0;
  } else {
    scene_.partner.type = PartnerType::none;  // nothing to attach a partner to
  }
  world_ = std::make_unique<PhysicsWorld>(scene_);
  n_ = world_->joint_count(arm_);
  substeps_ = static_cast<std::size_t>(std::llround(options_.control_period / options_.physics_dt));
  if (substeps_ == 0) substeps_ = 1;
  goals_.resize(n_);
  current_.assign(n_, 0.0);
  hw_error_.assign(n_, 0);
  if (has_partner_ && has_body_) {  // the body starts on the path, moving with it
    options_.partner_path(0.0, body_p_, body_v_);
  }
  update_partner();
}

void LiveArm::update_partner() {
  partner_ = LivePartner{};
  partner_.time = time_;
  if (!has_partner_) return;
  const PartnerSpec& spec = scene_.partner;
  Eigen::Vector3d path_v;
  options_.partner_path(time_, partner_.path, path_v);
  partner_.kind = has_body_ ? 2 : 1;
  partner_.position = has_body_ ? body_p_ : partner_.path;
  partner_.velocity = has_body_ ? body_v_ : path_v;
  const EndEffectorState ee = world_->end_effector(arm_);
  const SpringState sp = spring_between(ee.position, ee.velocity, partner_.position,
                                        partner_.velocity, spec.stiffness, spec.damping,
                                        spec.rest_length);
  partner_.anchor = ee.position;
  partner_.force = sp.force_on_self;
  partner_.spring_energy = sp.elastic_energy;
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
  const PartnerSpec& partner = scene_.partner;
  const double dt = options_.physics_dt;
  for (std::size_t s = 0; s < substeps_; ++s) {
    for (std::size_t j = 0; j < n_; ++j) {
      current_[j] = joint_torque(j, world_->q(arm_, j), world_->qd(arm_, j));
      world_->add_joint_torque(arm_, j, options_.torque_constant * current_[j]);
    }
    if (has_partner_) {
      // As an episode does: forces from the start of the physics step, the body integrated
      // by semi-implicit Euler after it (no gravity on the body).
      Eigen::Vector3d path_p, path_v;
      options_.partner_path(time_, path_p, path_v);
      const EndEffectorState ee = world_->end_effector(arm_);
      const SpringState sp = spring_between(ee.position, ee.velocity, has_body_ ? body_p_ : path_p,
                                            has_body_ ? body_v_ : path_v, partner.stiffness,
                                            partner.damping, partner.rest_length);
      world_->add_end_effector_force(arm_, sp.force_on_self);
      world_->step(dt);
      if (has_body_) {
        const PartnerBody& body = partner.body;
        const Eigen::Vector3d f = body.stiffness * (path_p - body_p_) +
                                  body.damping * (path_v - body_v_) - sp.force_on_self;
        body_v_ += (dt / body.mass) * f;
        body_p_ += dt * body_v_;
      }
    } else {
      world_->step(dt);
    }
    time_ += dt;
  }
  update_partner();
  if (has_partner_ && !(partner_.force.allFinite() && partner_.position.allFinite())) {
    r.error = "the partner's spring force is not finite (the simulation diverged)";
    return r;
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
