#include "imp/arm_bridge/hardware_episodes.hpp"

#include "imp/arm_bridge/trajectory_run.hpp"
#include "imp/physics/episode_summary.hpp"

#include <algorithm>
#include <cmath>

namespace imp::arm_bridge {
namespace {

constexpr double kLimitTolerance = 1e-3;  // rad: "at the limit", as the simulator counts it

physics::EpisodeOutcome invalid(std::string why) {
  physics::EpisodeOutcome o;
  o.summary.status = physics::EpisodeStatus::invalid_input;
  o.summary.reason = std::move(why);
  return o;
}

physics::EpisodeOutcome retry(std::string why) {
  physics::EpisodeOutcome o = invalid(std::move(why));
  o.retry_later = true;
  return o;
}

}  // namespace

HardwareEpisodes::HardwareEpisodes(ArmBridge& bridge, FixedRateLoop& loop, physics::Scene arm,
                                   HardwareEpisodeOptions options, const std::atomic<bool>* stop,
                                   OnCycle on_cycle)
    : bridge_(bridge),
      loop_(loop),
      arm_(std::move(arm)),
      options_(std::move(options)),
      stop_(stop),
      on_cycle_(std::move(on_cycle)) {}

std::string HardwareEpisodes::check(const physics::Scene& scene) const {
  return check_scene(scene, arm_, bridge_.config(), options_.dimension_tolerance);
}

std::string HardwareEpisodes::unavailable() const {
  const Lifecycle l = bridge_.lifecycle();
  if (l == Lifecycle::inactive || l == Lifecycle::active) return "";
  const std::string why = bridge_.status().last_error;
  return std::string("the arm is in ") + to_string(l) + (why.empty() ? "" : ": " + why);
}

TrajectoryRecord HardwareEpisodes::drive(
    const std::vector<double>& reference, const std::vector<double>& qd_reference,
    std::size_t cycles, const Gains& gains,
    std::function<void(std::size_t, const StateSample&, std::vector<double>&, std::vector<double>&)>
        gains_at) {
  TrajectoryRequest req;
  req.commander_id = options_.commander_id;
  req.q_reference = reference;
  req.qd_reference = qd_reference;
  req.kp = gains.kp;
  req.kd = gains.kd;
  req.torque_limit = gains.torque_limit;
  req.steps = cycles;
  req.first_sequence = sequence_;
  req.gains_at = std::move(gains_at);
  TrajectoryRecord rec = run_trajectory(bridge_, loop_, req, stop_, [&](const StateSample& s) {
    if (on_cycle_) on_cycle_(s);
  });
  sequence_ += cycles + 1;  // every cycle sent one command; never reuse a number
  timing_.overruns += rec.overruns;
  return rec;
}

physics::EpisodeOutcome HardwareEpisodes::run(const physics::EpisodeJob& job) {
  timing_ = {};
  const BridgeConfig& cfg = bridge_.config();
  const std::size_t n = cfg.joints.size();
  const physics::Scene& scene = job.scene;
  const gen::SampledTrajectory& traj = job.trajectory;
  const std::size_t steps = scene.timing.steps;
  const double dt = cfg.period_s();
  if (std::string why = check(scene); !why.empty()) return invalid(why);
  if (std::fabs(traj.control_period - scene.timing.control_period) > 1e-12 * scene.timing.control_period ||
      traj.joints != n || traj.steps < steps || traj.q_target.size() != (traj.steps + 1) * n ||
      traj.qd_target.size() != traj.q_target.size()) {
    return invalid("the trajectory does not fit the scene (" + std::to_string(traj.joints) +
                   " joints, " + std::to_string(traj.steps) + " steps of " +
                   std::to_string(traj.control_period) + " s)");
  }
  for (double v : traj.q_target) {
    if (!std::isfinite(v)) return invalid("trajectory has a non-finite joint target");
  }
  if (std::string why = unavailable(); !why.empty()) return retry(why);

  // The candidate's impedance: per episode, or per step for a state-dependent policy.
  const physics::Impedance first = job.policy.impedance(job.weights, job.base);
  if (auto why = physics::check_impedance(first, n); !why.empty()) return invalid(why);
  for (const auto& j : first.joints) {
    if (j.ki != 0.0) return invalid("the policy sets ki; the bridge's impedance has no integrator");
  }
  Gains base;
  for (std::size_t j = 0; j < n; ++j) {
    base.kp.push_back(job.base.joints[j].kp);
    base.kd.push_back(job.base.joints[j].kd);
    // The scene's torque limit, within what the servo's current limit allows anyway (so that
    // the bridge's clamp counter counts real clamps only).
    base.torque_limit.push_back(std::min(scene.learner().joints[j].actuation.torque_limit,
                                         cfg.joints[j].current_limit_a * cfg.torque_constant));
  }
  Gains candidate = base;
  for (std::size_t j = 0; j < n; ++j) {
    candidate.kp[j] = first.joints[j].kp;
    candidate.kd[j] = first.joints[j].kd;
  }

  // 0. A fresh reading of where the arm is.
  if (bridge_.status().counters.cycles == 0 || bridge_.lifecycle() == Lifecycle::inactive) {
    const StateSample& s = bridge_.cycle(loop_.now_s());
    if (on_cycle_) on_cycle_(s);
    bridge_.add_overruns(loop_.wait_next());
    if (std::string why = unavailable(); !why.empty()) return retry(why);
  }
  std::vector<double> start(n);
  for (std::size_t j = 0; j < n; ++j) start[j] = scene.learner().joints[j].initial;

  // 1. Home slowly: a straight line in joint space at the homing speed.
  const double t0 = loop_.now_s();
  {
    const std::vector<double> from = bridge_.state().q;
    double duration = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double v = std::min(options_.homing_speed, cfg.joints[j].velocity_limit);
      duration = std::max(duration, std::fabs(start[j] - from[j]) / v);
    }
    const std::size_t rows = static_cast<std::size_t>(std::ceil(duration / dt)) + 1;
    std::vector<double> ref(rows * n), qd_ref(rows * n, 0.0);
    for (std::size_t r = 0; r < rows; ++r) {
      const double a = rows > 1 ? static_cast<double>(r) / static_cast<double>(rows - 1) : 1.0;
      for (std::size_t j = 0; j < n; ++j) {
        ref[r * n + j] = from[j] + a * (start[j] - from[j]);
        if (r + 1 < rows && duration > 0) qd_ref[r * n + j] = (start[j] - from[j]) / duration;
      }
    }
    const TrajectoryRecord rec = drive(ref, qd_ref, rows, base);
    if (!rec.ok) return retry("homing: " + rec.error);
  }
  timing_.homing_s = loop_.now_s() - t0;

  // 2. Settle at the start posture while the candidate's gains come in (rate limit, ramp).
  const double t1 = loop_.now_s();
  {
    double wait = options_.settle_s;
    wait = std::max(wait, (1.0 - bridge_.ramp_progress()) * cfg.activation_ramp_s);
    for (std::size_t j = 0; j < n; ++j) {
      const double kp = std::min(candidate.kp[j], cfg.joints[j].kp_max);
      const double kd = std::min(candidate.kd[j], cfg.joints[j].kd_max);
      wait = std::max(wait, std::fabs(kp - bridge_.applied_kp()[j]) / cfg.kp_rate + dt);
      wait = std::max(wait, std::fabs(kd - bridge_.applied_kd()[j]) / cfg.kd_rate + dt);
    }
    wait = std::min(wait, options_.max_settle_s);
    const std::size_t cycles = static_cast<std::size_t>(std::ceil(wait / dt));
    const TrajectoryRecord rec = drive(start, {}, cycles, candidate);
    if (!rec.ok) return retry("settling: " + rec.error);
  }
  timing_.settle_s = loop_.now_s() - t1;

  // 3. The episode: cycle k writes the targets of step k; the state it reads is that at the
  //    end of step k-1. So steps + 1 cycles, and row k of the record is the state at t_k.
  const double t2 = loop_.now_s();
  std::vector<physics::Impedance> used(steps + 1, first);
  policy::FeatureState features;
  std::vector<double> obs_target(n), obs_q(n), obs_qd(n);
  auto gains_at = [&](std::size_t k, const StateSample& last, std::vector<double>& kp,
                      std::vector<double>& kd) {
    if (job.policy.state_dependent()) {
      const std::size_t row = std::min(k, steps);
      for (std::size_t j = 0; j < n; ++j) {
        obs_target[j] = traj.target(row, j);
        obs_q[j] = last.q[j];
        obs_qd[j] = last.qd[j];
      }
      physics::StepObservation obs;
      obs.step = k;
      obs.time = static_cast<double>(k) * dt;
      obs.q_target = &obs_target;
      obs.q = &obs_q;
      obs.qd = &obs_qd;
      used[std::min(k, steps)] = job.policy.impedance(job.weights, job.policy.features(obs, features), job.base);
    }
    const physics::Impedance& imp = used[std::min(k, steps)];
    for (std::size_t j = 0; j < n; ++j) {
      kp[j] = imp.joints[j].kp;
      kd[j] = imp.joints[j].kd;
    }
  };
  // The goal a cycle writes is held for the whole cycle, where the simulator's target moves on
  // inside the step (a first-order hold): the goal leads by half a period, the hold's mean.
  // servo_pd: the servo's PD acts on the position error and the measured velocity only, so
  // the impedance's kd qd* term is folded into the goal position, kp (q* + qd* kd/kp - q) - kd qd
  // = kp (q* - q) + kd (qd* - qd), the simulator's law. The gains are step 0's for the lead
  // of a state-dependent policy (its later gains are not known before the step).
  const bool fold_kd = cfg.mode == DriveMode::servo_pd;
  std::vector<double> ref((steps + 1) * n), qd_ref((steps + 1) * n);
  for (std::size_t k = 0; k <= steps; ++k) {
    for (std::size_t j = 0; j < n; ++j) {
      const double qd = traj.target_velocity(k, j);
      const double kp = first.joints[j].kp, kd = first.joints[j].kd;
      const double lead = 0.5 * dt + (fold_kd && kp > 0 ? kd / kp : 0.0);
      ref[k * n + j] = traj.target(k, j) + qd * lead;
      qd_ref[k * n + j] = qd;
    }
  }
  const TrajectoryRecord rec = drive(ref, qd_ref, steps + 1, candidate, gains_at);
  timing_.episode_s = loop_.now_s() - t2;
  if (!rec.ok) return retry("episode: " + rec.error);
  for (const auto& imp : used) {
    if (auto why = physics::check_impedance(imp, n); !why.empty()) return invalid(why);
  }

  // The idle hold keeps the arm where the episode ended, with the scene's gains.
  hold_q_ = rec.steps.back().q;
  hold_gains_ = base;
  idle_since_s_ = loop_.now_s();
  deactivated_ = false;

  // 4. The summary, as the simulator computes it (no partner: its terms are 0).
  physics::EpisodeOutcome out;
  physics::EpisodeSummary& sum = out.summary;
  physics::SummaryAccumulator acc(n);
  const physics::ArmSpec& arm = scene.learner();
  for (std::size_t k = 0; k < steps; ++k) {
    const StateSample& s = rec.steps[k + 1];
    double joint_energy = 0.0;
    bool limit_hit = false;
    for (std::size_t j = 0; j < n; ++j) {
      joint_energy += acc.joint(j, traj.target(k + 1, j) - s.q[j], used[k].joints[j].kp);
      acc.torque(s.effort[j]);
      limit_hit = limit_hit || s.q[j] <= arm.joints[j].lower + kLimitTolerance ||
                  s.q[j] >= arm.joints[j].upper - kLimitTolerance;
    }
    acc.end_step(joint_energy, 0.0, 0.0, limit_hit);
  }
  acc.finish(steps, sum);
  sum.status = physics::EpisodeStatus::ok;
  sum.steps_completed = steps;
  return out;
}

const StateSample& HardwareEpisodes::idle_cycle() {
  const double now = loop_.now_s();
  if (!deactivated_ && bridge_.lifecycle() == Lifecycle::active) {
    ImpedanceCommand c;
    c.commander_id = options_.commander_id;
    c.sequence = sequence_++;
    const bool done = now - idle_since_s_ >= options_.idle_hold_s;
    c.request = done ? Request::deactivate : Request::none;
    c.kp = hold_gains_.kp;
    c.kd = hold_gains_.kd;
    c.torque_limit = hold_gains_.torque_limit;
    c.q_target = hold_q_;
    bridge_.command(c, now);
    deactivated_ = done;
  }
  const StateSample& s = bridge_.cycle(now);
  if (on_cycle_) on_cycle_(s);
  bridge_.add_overruns(loop_.wait_next());
  return s;
}

}  // namespace imp::arm_bridge
