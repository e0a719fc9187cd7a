#include "imp/arm_bridge/arm_bridge.hpp"

#include "imp/arm_bridge/controllers.hpp"

#include <algorithm>
#include <cmath>

namespace imp::arm_bridge {

const char* to_string(Lifecycle s) {
  switch (s) {
    case Lifecycle::unconfigured: return "unconfigured";
    case Lifecycle::inactive: return "inactive";
    case Lifecycle::active: return "active";
    case Lifecycle::fault: return "fault";
    case Lifecycle::estop: return "estop";
  }
  return "?";
}

std::string hardware_error_names(std::uint8_t bits) {
  // Hardware Error Status (70) bits, DYNAMIXEL-FACTS §4.3.
  static const struct { std::uint8_t bit; const char* name; } kBits[] = {
      {0x01, "input voltage"}, {0x04, "overheating"}, {0x08, "motor encoder"},
      {0x10, "electrical shock"}, {0x20, "overload"}};
  std::string out;
  for (const auto& b : kBits) {
    if (!(bits & b.bit)) continue;
    if (!out.empty()) out += ", ";
    out += b.name;
  }
  if (bits & 0xC2) out += std::string(out.empty() ? "" : ", ") + "unknown bit";
  return out;
}

ArmBridge::ArmBridge(BridgeConfig config, ArmDriver& driver)
    : config_(std::move(config)),
      driver_(driver),
      scale_(servo_gain_scale(config_.torque_constant, config_.kp_per_p_tbl, config_.kd_per_d_tbl)),
      n_(config_.joints.size()) {
  want_kp_.assign(n_, config_.safe_kp);
  want_kd_.assign(n_, config_.safe_kd);
  want_tau_.assign(n_, config_.safe_torque_limit);
  want_q_.assign(n_, 0.0);
  want_qd_.assign(n_, 0.0);
  applied_kp_.assign(n_, 0.0);
  applied_kd_.assign(n_, 0.0);
  effective_kp_.assign(n_, 0.0);
  effective_kd_.assign(n_, 0.0);
  applied_q_.assign(n_, 0.0);
  hold_q_.assign(n_, 0.0);
  sample_.q.assign(n_, 0.0);
  sample_.qd.assign(n_, 0.0);
  sample_.effort.assign(n_, 0.0);
  sample_.q_target.assign(n_, 0.0);
}

std::string ArmBridge::configure() {
  if (driver_.joints() != n_) {
    return "the driver has " + std::to_string(driver_.joints()) + " joints, the configuration " +
           std::to_string(n_);
  }
  const std::string err = driver_.configure(config_.driver_setup());
  if (!err.empty()) {
    last_error_ = "configure: " + err;
    return err;
  }
  lifecycle_ = estop_engaged_ ? Lifecycle::estop : Lifecycle::inactive;
  return "";
}

ArmBridge::Gate ArmBridge::gate(const std::string& commander, std::uint64_t sequence) {
  const auto& allowed = config_.allowed_commanders;
  if (std::find(allowed.begin(), allowed.end(), commander) == allowed.end()) {
    ++counters_.commands_unknown;
    return Gate::unknown;
  }
  auto it = last_sequence_.find(commander);
  if (it != last_sequence_.end() && sequence <= it->second) {
    ++counters_.commands_stale;
    return Gate::stale;
  }
  return Gate::accepted;
}

bool ArmBridge::valid_vector(const std::vector<double>& v, bool allow_empty,
                             bool non_negative) const {
  if (v.empty()) return allow_empty;
  if (v.size() != n_) return false;
  for (double x : v) {
    if (!std::isfinite(x) || (non_negative && x < 0)) return false;
  }
  return true;
}

void ArmBridge::command(const ImpedanceCommand& c, double now_s) {
  if (gate(c.commander_id, c.sequence) != Gate::accepted) return;
  bool ok = valid_vector(c.kp, false, true) && valid_vector(c.kd, false, true) &&
            valid_vector(c.torque_limit, false, true) && valid_vector(c.q_target, true, false) &&
            valid_vector(c.qd_target, true, false) && std::isfinite(c.reference_period) &&
            c.reference_period >= 0 && static_cast<int>(c.request) <= 2;
  const bool has_reference = c.reference_period > 0 || !c.q_reference.empty();
  if (ok && has_reference) {
    ok = c.reference_period > 0 && !c.q_reference.empty() && c.q_reference.size() % n_ == 0 &&
         std::all_of(c.q_reference.begin(), c.q_reference.end(),
                     [](double x) { return std::isfinite(x); });
  }
  if (!ok) {
    ++counters_.commands_invalid;
    return;
  }
  last_sequence_[c.commander_id] = c.sequence;
  ++counters_.commands_accepted;
  last_valid_s_ = now_s;
  want_kp_ = c.kp;
  want_kd_ = c.kd;
  want_tau_ = c.torque_limit;
  if (has_reference) {
    reference_ = c.q_reference;
    ref_period_ = c.reference_period;
    ref_start_ = now_s;
    have_target_ = true;
  } else if (!c.q_target.empty()) {
    reference_.clear();
    want_q_ = c.q_target;
    have_target_ = true;
  }
  if (!c.q_target.empty() || has_reference) {
    want_qd_ = c.qd_target.empty() ? std::vector<double>(n_, 0.0) : c.qd_target;
  }
  if (c.request != Request::none) request_ = c.request;
}

void ArmBridge::setpoint(const Setpoint& s, double now_s) {
  if (gate(s.commander_id, s.sequence) != Gate::accepted) return;
  if (!valid_vector(s.q, false, false) || !valid_vector(s.qd, true, false)) {
    ++counters_.commands_invalid;
    return;
  }
  last_sequence_[s.commander_id] = s.sequence;
  ++counters_.commands_accepted;
  last_valid_s_ = now_s;
  reference_.clear();
  want_q_ = s.q;
  want_qd_ = s.qd.empty() ? std::vector<double>(n_, 0.0) : s.qd;
  have_target_ = true;
}

void ArmBridge::estop(const EStop& e) {
  if (e.engage) {
    if (!estop_engaged_) estop_applied_ = false;
    estop_engaged_ = true;
    estop_operator_ = e.operator_id;
    last_error_ = "e-stop by '" + e.operator_id + "'" + (e.reason.empty() ? "" : ": " + e.reason);
  } else if (estop_engaged_) {
    estop_engaged_ = false;
    estop_operator_.clear();
    if (lifecycle_ == Lifecycle::estop) lifecycle_ = Lifecycle::inactive;
  }
}

void ArmBridge::stop(const std::string& why) {
  estop_engaged_ = true;
  estop_applied_ = true;
  estop_operator_ = "signal";
  if (lifecycle_ == Lifecycle::unconfigured) return;
  torque_off(lifecycle_ == Lifecycle::fault ? Lifecycle::fault : Lifecycle::estop, why);
}

void ArmBridge::torque_off(Lifecycle next, const std::string& why) {
  const std::string err = driver_.set_torque(false);
  lifecycle_ = next;
  last_error_ = err.empty() ? why : why + " (torque off failed: " + err + ")";
  holding_ = false;
  request_ = Request::none;
}

void ArmBridge::fault(const std::string& why) {
  if (std::find(faults_.begin(), faults_.end(), why) == faults_.end() && faults_.size() < 16) {
    faults_.push_back(why);
  }
  if (lifecycle_ != Lifecycle::fault) torque_off(Lifecycle::fault, why);
}

void ArmBridge::activate(double now_s, const ArmReading& r) {
  // The first goals are the present posture with zero gains: enabling torque moves nothing.
  std::vector<JointGoal> goals(n_);
  for (std::size_t j = 0; j < n_; ++j) {
    applied_q_[j] = r.joints[j].position_rad;
    // The ramp starts from the safe gains: with the target at the measured angle they exert no
    // torque at first, yet hold the arm against gravity while the commanded gains ramp in.
    applied_kp_[j] = std::min(config_.safe_kp, config_.joints[j].kp_max);
    applied_kd_[j] = std::min(config_.safe_kd, config_.joints[j].kd_max);
    goals[j].position_rad = applied_q_[j];
  }
  if (!have_target_) want_q_ = applied_q_;  // no target yet: hold where it is
  std::string err = driver_.write(goals);
  if (err.empty()) err = driver_.set_torque(true);
  if (!err.empty()) {
    driver_.set_torque(false);
    last_error_ = "activation failed: " + err;
    return;
  }
  lifecycle_ = Lifecycle::active;
  activated_s_ = now_s;
  last_valid_s_ = now_s;
  ramp_ = 0.0;
  holding_ = false;
  last_error_.clear();
}

std::vector<double> ArmBridge::reference_target(double now_s) const {
  if (reference_.empty()) return want_q_;
  const std::size_t rows = reference_.size() / n_;
  const double k = std::floor((now_s - ref_start_) / ref_period_);
  const std::size_t row = k <= 0 ? 0 : std::min(rows - 1, static_cast<std::size_t>(k));
  return std::vector<double>(reference_.begin() + static_cast<long>(row * n_),
                             reference_.begin() + static_cast<long>((row + 1) * n_));
}

void ArmBridge::control(double now_s, double dt, const ArmReading& r) {
  // Command watchdog: silence -> hold the posture with safe gains -> torque off.
  const double silence = now_s - last_valid_s_;
  if (silence > config_.torque_off_after_s) {
    sample_.fault_flags |= fault_bit::watchdog_off;
    torque_off(Lifecycle::inactive, "command watchdog: no valid command for " +
                                        std::to_string(silence) + " s, torque off");
    return;
  }
  std::vector<double> goal_q, goal_qd, goal_kp, goal_kd, goal_tau;
  if (silence > config_.hold_after_s) {
    if (!holding_) {
      holding_ = true;
      ++counters_.watchdog_holds;
      // The target jumps to where the arm is (not where it was going): no effort from kp.
      for (std::size_t j = 0; j < n_; ++j) hold_q_[j] = applied_q_[j] = r.joints[j].position_rad;
    }
    sample_.fault_flags |= fault_bit::watchdog_hold;
    goal_q = hold_q_;
    goal_qd.assign(n_, 0.0);
    goal_kp.assign(n_, config_.safe_kp);
    goal_kd.assign(n_, config_.safe_kd);
    goal_tau.assign(n_, config_.safe_torque_limit);
  } else {
    holding_ = false;
    goal_q = reference_target(now_s);
    goal_qd = want_qd_;
    goal_kp = want_kp_;
    goal_kd = want_kd_;
    goal_tau = want_tau_;
  }

  ramp_ = config_.activation_ramp_s > 0
              ? std::min(1.0, (now_s - activated_s_) / config_.activation_ramp_s)
              : 1.0;
  bool clamped = false;
  std::vector<JointGoal> goals(n_);
  for (std::size_t j = 0; j < n_; ++j) {
    const JointConfig& jc = config_.joints[j];
    const JointReading& jr = r.joints[j];
    // Gains: clamped to the joint's maximum, then rate-limited.
    const double kp_goal = std::min(goal_kp[j], jc.kp_max);
    const double kd_goal = std::min(goal_kd[j], jc.kd_max);
    clamped |= kp_goal != goal_kp[j] || kd_goal != goal_kd[j];
    const double dkp = config_.kp_rate * dt, dkd = config_.kd_rate * dt;
    applied_kp_[j] += std::clamp(kp_goal - applied_kp_[j], -dkp, dkp);
    applied_kd_[j] += std::clamp(kd_goal - applied_kd_[j], -dkd, dkd);
    // Target: inside the limits with their margin, moving no faster than the velocity limit.
    const double lo = jc.min_rad + config_.position_margin, hi = jc.max_rad - config_.position_margin;
    const double q_goal = std::clamp(goal_q[j], lo, hi);
    clamped |= q_goal != goal_q[j];
    const double step = jc.velocity_limit * dt;
    applied_q_[j] += std::clamp(q_goal - applied_q_[j], -step, step);
    applied_q_[j] = std::clamp(applied_q_[j], lo, hi);
    const double qd_goal = std::clamp(goal_qd[j], -jc.velocity_limit, jc.velocity_limit);
    clamped |= qd_goal != goal_qd[j];

    // Activation ramp: from the safe gains (or the commanded ones, if lower) to the commanded.
    const double kp_from = std::min(config_.safe_kp, applied_kp_[j]);
    const double kd_from = std::min(config_.safe_kd, applied_kd_[j]);
    effective_kp_[j] = kp_from + ramp_ * (applied_kp_[j] - kp_from);
    effective_kd_[j] = kd_from + ramp_ * (applied_kd_[j] - kd_from);
    JointCommand jcmd;
    jcmd.q = applied_q_[j];
    jcmd.qd = qd_goal;
    jcmd.kp = effective_kp_[j];
    jcmd.kd = effective_kd_[j];
    jcmd.torque_limit = goal_tau[j];
    const JointOutput out =
        config_.mode == DriveMode::host_torque
            ? host_torque_output(jr, jcmd, jc, config_.position_margin, config_.torque_constant)
            : servo_pd_output(jr, jcmd, jc, config_.torque_constant, scale_);
    clamped |= out.clamped;
    goals[j] = out.goal;
  }
  if (clamped) {
    ++counters_.clamps;
    sample_.fault_flags |= fault_bit::limit_clamp;
  }
  const std::string err = driver_.write(goals);
  if (!err.empty()) last_error_ = "write: " + err;
}

const StateSample& ArmBridge::cycle(double now_s) {
  const double dt = last_cycle_s_ < 0 ? config_.period_s() : std::max(0.0, now_s - last_cycle_s_);
  last_cycle_s_ = now_s;
  ++counters_.cycles;
  sample_.cycle = counters_.cycles;
  sample_.time_s = now_s;
  sample_.fault_flags = 0;

  // 1. A new e-stop: torque off before reading or writing anything.
  if (estop_engaged_ && !estop_applied_) {
    estop_applied_ = true;
    if (lifecycle_ != Lifecycle::unconfigured) {
      torque_off(lifecycle_ == Lifecycle::fault ? Lifecycle::fault : Lifecycle::estop,
                 last_error_);
    }
  }
  if (estop_engaged_) sample_.fault_flags |= fault_bit::estop;
  if (lifecycle_ == Lifecycle::unconfigured) {
    ++sample_.sequence;
    return sample_;
  }

  // 2. Read; N failed reads in a row: the link is lost, torque off (as far as it can be sent).
  const ArmReading r = driver_.read();
  if (!r.ok || r.joints.size() != n_) {
    ++counters_.read_failures;
    ++failed_reads_;
    sample_.fault_flags |= fault_bit::read_failure;
    sample_.torque_enabled = false;  // unknown this cycle: never claim it is on
    last_error_ = "read: " + (r.ok ? std::string("wrong joint count") : r.error);
    if (failed_reads_ >= config_.lost_link_reads) {
      sample_.fault_flags |= fault_bit::link_lost;
      fault("serial link lost after " + std::to_string(failed_reads_) +
            " failed reads: " + (r.ok ? std::string("wrong joint count") : r.error));
    }
    sample_.lifecycle = lifecycle_;
    ++sample_.sequence;
    return sample_;
  }
  failed_reads_ = 0;

  bool torque_on = true;
  for (std::size_t j = 0; j < n_; ++j) {
    const JointReading& jr = r.joints[j];
    sample_.q[j] = jr.position_rad;
    sample_.qd[j] = jr.velocity_rad_s;
    sample_.effort[j] = jr.current_a * config_.torque_constant;
    torque_on = torque_on && jr.torque_enabled;
    sample_.fault_flags |= jr.hardware_error;
  }
  sample_.torque_enabled = torque_on;

  // 3. Hardware errors: stop, and name them.
  for (std::size_t j = 0; j < n_; ++j) {
    if (r.joints[j].hardware_error == 0) continue;
    fault("joint " + config_.joints[j].name + " (id " + std::to_string(config_.joints[j].servo_id) +
          "): " + hardware_error_names(r.joints[j].hardware_error));
  }

  // 4. Requests, then control.
  const Request req = request_;
  request_ = Request::none;
  if (lifecycle_ == Lifecycle::inactive && req == Request::activate) {
    activate(now_s, r);
  } else if (lifecycle_ == Lifecycle::active && req == Request::deactivate) {
    torque_off(Lifecycle::inactive, "deactivated by command");
  } else if (req == Request::activate && lifecycle_ != Lifecycle::active) {
    last_error_ = std::string("activation refused: the arm is in ") + to_string(lifecycle_);
  }
  if (lifecycle_ == Lifecycle::active) {
    control(now_s, dt, r);
  } else {
    for (std::size_t j = 0; j < n_; ++j) applied_q_[j] = r.joints[j].position_rad;
    ramp_ = 0.0;
  }
  sample_.q_target = applied_q_;
  sample_.lifecycle = lifecycle_;
  ++sample_.sequence;
  return sample_;
}

StatusReport ArmBridge::status() const {
  StatusReport s;
  s.lifecycle = lifecycle_;
  s.faults = faults_;
  s.last_error = last_error_;
  s.estop_operator = estop_operator_;
  s.ramp_progress = lifecycle_ == Lifecycle::active ? ramp_ : 0.0;
  s.counters = counters_;
  return s;
}

}  // namespace imp::arm_bridge
