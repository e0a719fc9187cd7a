#pragma once
// "Run this trajectory with these gains in real time and return the per-step record": the
// place where the bridge becomes an episode worker (issue 8 item 5). It activates the arm if
// it is inactive, feeds the reference as one command per cycle (so the command watchdog stays
// fed), and records every cycle's state. No DDS; the caller owns the loop and the bridge.

#include "imp/arm_bridge/arm_bridge.hpp"
#include "imp/arm_bridge/fixed_rate_loop.hpp"

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace imp::arm_bridge {

struct TrajectoryRequest {
  std::string commander_id;         // must be one of the bridge's allowed commanders
  std::vector<double> q_reference;  // (steps + 1) x joints, rad
  std::vector<double> qd_reference; // the same shape, rad/s (empty: zero)
  std::vector<double> kp, kd, torque_limit;  // per joint, N m/rad, N m s/rad, N m
  std::size_t steps = 0;            // control cycles to run
  std::uint64_t first_sequence = 1; // the commands' sequence numbers start here
  /// Optional: the gains of cycle k (replacing kp, kd), given the last sample before it (a
  /// state-dependent impedance; it sees the state one cycle old). Empty: kp, kd throughout.
  std::function<void(std::size_t k, const StateSample& last, std::vector<double>& kp,
                     std::vector<double>& kd)>
      gains_at;
};

struct TrajectoryRecord {
  bool ok = false;
  std::string error;                // why not ok (fault, e-stop, refused activation, stopped)
  std::vector<StateSample> steps;   // one per cycle, in order
  std::uint64_t overruns = 0;       // deadlines the loop missed during the run
};

/// Runs `req.steps` cycles of `bridge` on `loop`, stopping early on a fault, an e-stop or when
/// `stop` becomes true. `step` is called after each cycle (for publishing); it may be empty.
template <class OnStep>
TrajectoryRecord run_trajectory(ArmBridge& bridge, FixedRateLoop& loop, const TrajectoryRequest& req,
                                const std::atomic<bool>* stop, OnStep&& step);

TrajectoryRecord run_trajectory(ArmBridge& bridge, FixedRateLoop& loop, const TrajectoryRequest& req,
                                const std::atomic<bool>* stop = nullptr);

}  // namespace imp::arm_bridge

#include "imp/arm_bridge/trajectory_run_impl.hpp"
