#include "imp/physics/episode.hpp"

#include "imp/physics/episode_summary.hpp"
#include "imp/physics/interaction.hpp"
#include "imp/physics/joint_servo.hpp"

#include "imp/common/random.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace imp::physics {
namespace {

constexpr double kMaxJointSpeed = 1e3;     // rad/s: beyond this the state has blown up
constexpr double kMaxLimitOvershoot = 0.5; // rad past a limit: the limit solver has failed
constexpr double kLimitTolerance = 1e-3;   // rad: "at the limit" for limit_hits

JointActuation with_impedance(JointActuation a, const JointImpedance& imp) {
  a.kp = imp.kp;
  a.ki = imp.ki;
  a.kd = imp.kd;
  a.max_impulse = imp.max_impulse;
  return a;
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("spring modulation: " + what);
}

void check_time(const DrawnTime& t, bool positive, const char* name) {
  require(std::isfinite(t.lo) && std::isfinite(t.hi) && t.lo <= t.hi,
          std::string(name) + " must be finite with lo <= hi");
  require(positive ? t.lo > 0.0 : t.lo >= 0.0,
          std::string(name) + (positive ? " must be > 0" : " must be >= 0"));
}

bool valid_factor(double f) { return std::isfinite(f) && f >= 0.0; }

// A fixed time consumes a draw all the same, so that which draw goes to which time does not
// depend on whether earlier ones were ranges (as the trajectory's frequency modulation).
double draw(Xoshiro256& rng, const DrawnTime& t) {
  const double u = rng.uniform();
  return t.lo == t.hi ? t.lo : t.lo + (t.hi - t.lo) * u;
}

}  // namespace

std::string check_trajectory(const Scene& scene, const gen::SampledTrajectory& t) {
  const Timing& timing = scene.timing;
  if (std::fabs(t.control_period - timing.control_period) > 1e-12 * timing.control_period) {
    return "trajectory control period " + std::to_string(t.control_period) +
           " s differs from the scene's " + std::to_string(timing.control_period) + " s";
  }
  if (t.steps < timing.steps) {
    return "trajectory has " + std::to_string(t.steps) + " steps, the scene needs " +
           std::to_string(timing.steps);
  }
  const std::size_t samples = t.steps + 1;
  for (const ArmSpec& arm : scene.arms) {
    if (arm.targets == TargetSource::trajectory && arm.joints.size() != t.joints) {
      return "trajectory drives " + std::to_string(t.joints) + " joints, arm '" + arm.name +
             "' has " + std::to_string(arm.joints.size());
    }
  }
  if (t.q_target.size() != samples * t.joints || t.qd_target.size() != samples * t.joints) {
    return "trajectory target arrays do not hold (steps + 1) x joints samples";
  }
  for (double v : t.q_target) {
    if (!std::isfinite(v)) return "trajectory has a non-finite joint target";
  }
  const PartnerType p = scene.partner.type;
  if (p == PartnerType::spring_to_path &&
      (t.partner != gen::PartnerKind::path || t.partner_position.size() != samples ||
       t.partner_velocity.size() != samples)) {
    return "scene partner 'spring_to_path' needs a trajectory with a partner path";
  }
  if (p == PartnerType::force &&
      (t.partner != gen::PartnerKind::force || t.partner_force.size() != samples)) {
    return "scene partner 'force' needs a trajectory with a partner force";
  }
  return {};
}

SpringSchedule::SpringSchedule(const SpringModulation& m) : kind_(m.kind), cosine_(m.cosine) {
  Xoshiro256 rng(m.seed);
  switch (m.kind) {
    case SpringModulationKind::constant: break;
    case SpringModulationKind::steps: {
      const std::size_t n = m.times.size();
      require(n > 0, "steps need at least one time");
      require(m.stiffness_factors.empty() || m.stiffness_factors.size() == n,
              "one stiffness factor per time");
      require(m.damping_factors.empty() || m.damping_factors.size() == n,
              "one damping factor per time");
      for (std::size_t i = 0; i < n; ++i) {
        check_time(m.times[i], false, "a time");
        // Ordered whatever the draws: each time's range starts where the previous one's ends.
        require(i == 0 || m.times[i].lo >= m.times[i - 1].hi, "times must not overlap or decrease");
        Factors f;
        if (!m.stiffness_factors.empty()) f.stiffness = m.stiffness_factors[i];
        if (!m.damping_factors.empty()) f.damping = m.damping_factors[i];
        require(valid_factor(f.stiffness) && valid_factor(f.damping),
                "factors must be finite and >= 0");
        times_.push_back(draw(rng, m.times[i]));
        factors_.push_back(f);
      }
      break;
    }
    case SpringModulationKind::ramp: {
      check_time(m.start_time, false, "start_time");
      check_time(m.duration, true, "duration");
      require(valid_factor(m.stiffness_factor) && valid_factor(m.damping_factor),
              "factors must be finite and >= 0");
      const double start = draw(rng, m.start_time);
      const double duration = draw(rng, m.duration);
      times_ = {start, start + duration};
      factors_ = {Factors{m.stiffness_factor, m.damping_factor}};
      break;
    }
  }
}

SpringSchedule::Factors SpringSchedule::at(double t) const {
  switch (kind_) {
    case SpringModulationKind::constant: return {};
    case SpringModulationKind::steps: {
      Factors f;
      for (std::size_t i = 0; i < times_.size() && times_[i] <= t; ++i) f = factors_[i];
      return f;
    }
    case SpringModulationKind::ramp: {
      if (t <= times_[0]) return {};
      if (t >= times_[1]) return factors_[0];
      const double u = (t - times_[0]) / (times_[1] - times_[0]);
      const double w = cosine_ ? 0.5 * (1.0 - std::cos(M_PI * u)) : u;
      return {1.0 + (factors_[0].stiffness - 1.0) * w, 1.0 + (factors_[0].damping - 1.0) * w};
    }
  }
  return {};
}

const char* to_string(EpisodeStatus status) {
  switch (status) {
    case EpisodeStatus::ok: return "ok";
    case EpisodeStatus::invalid_input: return "invalid_input";
    case EpisodeStatus::diverged: return "diverged";
  }
  return "?";
}

EpisodeRunner::EpisodeRunner(Scene scene)
    : scene_(std::move(scene)),
      world_(std::make_unique<PhysicsWorld>(scene_)),
      spring_schedule_(scene_.partner.modulation) {}

EpisodeResult EpisodeRunner::run(const gen::SampledTrajectory& traj, const Impedance& impedance,
                                 const EpisodeOptions& options) {
  EpisodeResult result;
  EpisodeSummary& sum = result.summary;
  const std::size_t learner = scene_.learner_index();
  const std::size_t teacher = scene_.teacher_index();
  const ArmSpec& learner_arm = scene_.arms[learner];
  const std::size_t nl = learner_arm.joints.size();
  sum.tracking_rmse.assign(nl, 0.0);

  SummaryAccumulator acc(nl);
  auto fail = [&](EpisodeStatus status, std::string reason) {
    acc.partial(sum);
    sum.status = status;
    sum.reason = std::move(reason);
    return result;
  };
  if (auto why = check_trajectory(scene_, traj); !why.empty()) {
    return fail(EpisodeStatus::invalid_input, why);
  }
  if (auto why = check_impedance(impedance, nl); !why.empty()) {
    return fail(EpisodeStatus::invalid_input, why);
  }

  world_->reset();
  const Timing& timing = scene_.timing;
  const double dt = timing.physics_dt();
  const double T = timing.control_period;
  const PartnerSpec& partner = scene_.partner;

  // Per-joint servos and the actuation in force, all arms concatenated.
  std::vector<std::size_t> arm_of, joint_of;
  for (std::size_t a = 0; a < scene_.arms.size(); ++a) {
    for (std::size_t j = 0; j < scene_.arms[a].joints.size(); ++j) {
      arm_of.push_back(a);
      joint_of.push_back(j);
      if (options.record) {
        result.record.joint_names.push_back(scene_.arms[a].name + "." +
                                            scene_.arms[a].joints[j].name);
      }
    }
  }
  const std::size_t nj = arm_of.size();
  std::vector<JointServo> servos(nj);
  std::vector<JointActuation> actuation(nj);
  std::vector<double> target(nj), target_vel(nj), torque(nj, 0.0);
  std::vector<double> obs_target(nl), obs_q(nl), obs_qd(nl);
  Impedance imp = impedance;
  SpringState spring;
  double energy = 0.0;  // the partner's work so far (recorded per row)
  // The partner's own body (spring_to_path with a body): a point mass between the interaction
  // spring and the path, integrated like the arm (semi-implicit Euler, forces from the start
  // of the physics step). It starts on the path, moving with it.
  const PartnerBody& body = partner.body;
  const bool has_body = partner.type == PartnerType::spring_to_path && body.mass > 0.0;
  Eigen::Vector3d body_p = Eigen::Vector3d::Zero(), body_v = Eigen::Vector3d::Zero();
  if (has_body) {
    body_p = traj.partner_position[0];
    body_v = traj.partner_velocity[0];
  }
  if (options.record) result.record.steps.reserve(timing.steps);

  // Interaction at physics time step k + alpha: the force on the learner's end effector.
  // The coupling spring's stiffness and damping at that time (the scene's, unless modulated:
  // the unmodulated path uses them untouched, so its episodes stay bit-identical).
  const bool modulated = !spring_schedule_.constant();
  auto interaction = [&](std::size_t k, double alpha, const EndEffectorState& ee) {
    SpringState s;
    double stiffness = partner.stiffness, damping = partner.damping;
    if (modulated) {
      const SpringSchedule::Factors f =
          spring_schedule_.at((static_cast<double>(k) + alpha) * T);
      stiffness *= f.stiffness;
      damping *= f.damping;
    }
    switch (partner.type) {
      case PartnerType::spring_to_path: {
        const Eigen::Vector3d p = (1 - alpha) * traj.partner_position[k] +
                                  alpha * traj.partner_position[k + 1];
        const Eigen::Vector3d v = (1 - alpha) * traj.partner_velocity[k] +
                                  alpha * traj.partner_velocity[k + 1];
        if (has_body) {
          s = spring_between(ee.position, ee.velocity, body_p, body_v, stiffness, damping,
                             partner.rest_length);
          break;
        }
        s = spring_between(ee.position, ee.velocity, p, v, stiffness, damping,
                           partner.rest_length);
        break;
      }
      case PartnerType::arm_coupling: {
        const EndEffectorState other = world_->end_effector(teacher);
        s = spring_between(ee.position, ee.velocity, other.position, other.velocity, stiffness,
                           damping, partner.rest_length);
        break;
      }
      case PartnerType::force:
        s.force_on_self = (1 - alpha) * traj.partner_force[k] + alpha * traj.partner_force[k + 1];
        break;
      case PartnerType::none: break;
    }
    return s;
  };

  for (std::size_t k = 0; k < timing.steps; ++k) {
    if (options.keep_going && k % 32 == 0 && k > 0 && !options.keep_going()) {
      result.stopped = true;
      return fail(EpisodeStatus::invalid_input, "stopped at step " + std::to_string(k));
    }
    for (std::size_t i = 0; i < nj; ++i) {
      const ArmSpec& arm = scene_.arms[arm_of[i]];
      const bool driven = arm.targets == TargetSource::trajectory;
      target[i] = driven ? traj.target(k, joint_of[i]) : arm.joints[joint_of[i]].initial;
      target_vel[i] = driven ? traj.target_velocity(k, joint_of[i]) : 0.0;
    }
    if (options.on_step) {
      for (std::size_t j = 0; j < nl; ++j) {
        obs_q[j] = world_->q(learner, j);
        obs_qd[j] = world_->qd(learner, j);
      }
      std::size_t first = 0;
      while (arm_of[first] != learner) ++first;
      std::copy_n(target.begin() + first, nl, obs_target.begin());
      StepObservation obs;
      obs.step = k;
      obs.time = static_cast<double>(k) * T;
      obs.q_target = &obs_target;
      obs.q = &obs_q;
      obs.qd = &obs_qd;
      obs.interaction_force = spring.force_on_self;
      obs.spring_energy = spring.elastic_energy;
      obs.energy_transferred = energy;
      options.on_step(obs, imp);
      if (auto why = check_impedance(imp, nl); !why.empty()) {
        return fail(EpisodeStatus::invalid_input, "step " + std::to_string(k) + ": " + why);
      }
    }
    for (std::size_t i = 0; i < nj; ++i) {
      const JointActuation& base = scene_.arms[arm_of[i]].joints[joint_of[i]].actuation;
      actuation[i] = arm_of[i] == learner ? with_impedance(base, imp.joints[joint_of[i]]) : base;
    }

    double step_energy = 0.0;
    bool limit_hit = false;
    for (std::size_t s = 0; s < timing.substeps; ++s) {
      for (std::size_t i = 0; i < nj; ++i) {
        const std::size_t a = arm_of[i], j = joint_of[i];
        // First-order hold: the servo follows the target's tangent inside the control step,
        // so that a moving target does not kick the stiff joints once per control step.
        const double e = target[i] + target_vel[i] * (static_cast<double>(s) * dt) - world_->q(a, j);
        const double de = target_vel[i] - world_->qd(a, j);
        const double out = servos[i].update(actuation[i], e, de, dt);
        if (actuation[i].mode == ActuationMode::torque_pid) {
          world_->add_joint_torque(a, j, out);
        } else if (actuation[i].mode == ActuationMode::velocity_motor) {
          world_->set_motor(a, j, out, actuation[i].max_impulse);
        }
        torque[i] = actuation[i].mode == ActuationMode::torque_pid ? out : 0.0;
      }
      const double alpha = static_cast<double>(s) / static_cast<double>(timing.substeps);
      const EndEffectorState ee = world_->end_effector(learner);
      const SpringState sp = interaction(k, alpha, ee);
      if (partner.type != PartnerType::none) {
        world_->add_end_effector_force(learner, sp.force_on_self);
        if (partner.type == PartnerType::arm_coupling) {
          world_->add_end_effector_force(teacher, -sp.force_on_self);
        }
      }
      step_energy += sp.force_on_self.dot(ee.velocity) * dt;
      world_->step(dt);
      if (has_body) {
        const Eigen::Vector3d path_p = (1 - alpha) * traj.partner_position[k] +
                                       alpha * traj.partner_position[k + 1];
        const Eigen::Vector3d path_v = (1 - alpha) * traj.partner_velocity[k] +
                                       alpha * traj.partner_velocity[k + 1];
        const Eigen::Vector3d f = body.stiffness * (path_p - body_p) +
                                  body.damping * (path_v - body_v) - sp.force_on_self;
        body_v += (dt / body.mass) * f;
        body_p += dt * body_v;
      }

      for (std::size_t i = 0; i < nj; ++i) {
        const std::size_t a = arm_of[i], j = joint_of[i];
        if (actuation[i].mode == ActuationMode::velocity_motor) {
          torque[i] = world_->motor_torque(a, j);
        }
        const double q = world_->q(a, j), qd = world_->qd(a, j);
        const JointSpec& js = scene_.arms[a].joints[j];
        if (!std::isfinite(q) || !std::isfinite(qd) || std::fabs(qd) > kMaxJointSpeed ||
            q < js.lower - kMaxLimitOvershoot || q > js.upper + kMaxLimitOvershoot) {
          sum.steps_completed = k;
          return fail(EpisodeStatus::diverged,
                      "step " + std::to_string(k) + ": joint " + scene_.arms[a].name + "." +
                          js.name + " reached q = " + std::to_string(q) +
                          " rad, qd = " + std::to_string(qd) + " rad/s");
        }
        if (a == learner) {
          acc.torque(torque[i]);
          limit_hit = limit_hit || world_->limit_active(a, j) ||
                      q <= js.lower + kLimitTolerance || q >= js.upper - kLimitTolerance;
        }
      }
    }
    energy += step_energy;

    // End-of-step state: the interaction at the next sample, the joints' virtual springs.
    const EndEffectorState ee = world_->end_effector(learner);
    spring = interaction(k, 1.0, ee);
    if (!finite(spring.force_on_self) || !std::isfinite(spring.elastic_energy)) {
      sum.steps_completed = k;
      return fail(EpisodeStatus::diverged, "step " + std::to_string(k) +
                                               ": non-finite interaction force");
    }
    // Errors compare like with like: the state at t_{k+1} with the target at t_{k+1}.
    for (std::size_t i = 0; i < nj; ++i) {
      if (scene_.arms[arm_of[i]].targets == TargetSource::trajectory) {
        target[i] = traj.target(k + 1, joint_of[i]);
      }
    }
    double joint_energy = 0.0;
    for (std::size_t i = 0, j = 0; i < nj; ++i) {
      if (arm_of[i] != learner) continue;
      joint_energy += acc.joint(j, target[i] - world_->q(learner, j), imp.joints[j].kp);
      ++j;
    }
    acc.end_step(joint_energy, spring.elastic_energy, step_energy, limit_hit);

    if (options.record) {
      StepRecord row;
      row.time = static_cast<double>(k + 1) * T;
      row.q_target = target;
      row.q.resize(nj);
      row.qd.resize(nj);
      for (std::size_t i = 0; i < nj; ++i) {
        row.q[i] = world_->q(arm_of[i], joint_of[i]);
        row.qd[i] = world_->qd(arm_of[i], joint_of[i]);
      }
      row.torque = torque;
      row.interaction_force = spring.force_on_self;
      row.spring_elongation = spring.elongation;
      row.spring_energy = spring.elastic_energy;
      row.joint_spring_energy = joint_energy;
      row.power = step_energy / T;
      row.energy_transferred = energy;
      result.record.steps.push_back(std::move(row));
    }
    sum.steps_completed = k + 1;
  }

  acc.finish(timing.steps, sum);
  return result;
}

}  // namespace imp::physics
