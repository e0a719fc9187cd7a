#pragma once
// Template body of run_trajectory (trajectory_run.hpp).

#include <algorithm>

namespace imp::arm_bridge {

template <class OnStep>
TrajectoryRecord run_trajectory(ArmBridge& bridge, FixedRateLoop& loop, const TrajectoryRequest& req,
                                const std::atomic<bool>* stop, OnStep&& step) {
  TrajectoryRecord rec;
  const std::size_t n = bridge.config().joints.size();
  if (n == 0 || req.q_reference.size() % n != 0 || req.q_reference.empty()) {
    rec.error = "the reference is not rows x " + std::to_string(n) + " joints";
    return rec;
  }
  const std::size_t rows = req.q_reference.size() / n;
  std::uint64_t seq = req.first_sequence;
  const std::uint64_t overruns_before = loop.overruns();
  for (std::size_t k = 0; k < req.steps; ++k) {
    if (stop && stop->load()) {
      rec.error = "stopped";
      break;
    }
    const std::size_t row = std::min(k, rows - 1);
    ImpedanceCommand c;
    c.commander_id = req.commander_id;
    c.sequence = seq++;
    c.request = bridge.lifecycle() == Lifecycle::inactive ? Request::activate : Request::none;
    c.kp = req.kp;
    c.kd = req.kd;
    if (req.gains_at) req.gains_at(k, bridge.state(), c.kp, c.kd);
    c.torque_limit = req.torque_limit;
    c.q_target.assign(req.q_reference.begin() + static_cast<long>(row * n),
                      req.q_reference.begin() + static_cast<long>((row + 1) * n));
    if (!req.qd_reference.empty()) {
      c.qd_target.assign(req.qd_reference.begin() + static_cast<long>(row * n),
                         req.qd_reference.begin() + static_cast<long>((row + 1) * n));
    }
    const double now = loop.now_s();
    bridge.command(c, now);
    const StateSample& s = bridge.cycle(now);
    rec.steps.push_back(s);
    step(s);
    if (k > 0 && bridge.lifecycle() != Lifecycle::active) {
      rec.error = std::string("the arm left active: ") + to_string(bridge.lifecycle()) + ": " +
                  bridge.status().last_error;
      break;
    }
    bridge.add_overruns(loop.wait_next());
  }
  rec.overruns = loop.overruns() - overruns_before;
  rec.ok = rec.error.empty() && rec.steps.size() == req.steps;
  return rec;
}

}  // namespace imp::arm_bridge
