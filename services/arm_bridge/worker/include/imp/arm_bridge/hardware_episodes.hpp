#pragma once
// Episodes on the arm: what imp-arm-bridge --worker runs for each candidate a learner sends
// (the same requests and results as imp-physics; docs/arm-bridge.md, "Learning on the arm").
// Per candidate:
//   1. home: from the present posture to the scene's start posture (its joints' initial
//      angles) along a straight line in joint space at no more than `homing_speed` (and each
//      joint's velocity limit), with the scene's own gains;
//   2. settle: hold the start posture with the candidate's first gains until the bridge's
//      rate limit and activation ramp have let them in, and at least `settle_s`;
//   3. run: the trajectory's targets, one row per control cycle in real time, the candidate's
//      impedance per step as the simulator derives it (policy -> kp, kd; state-dependent
//      policies see the state one cycle old), through run_trajectory;
//   4. summarise the recorded states with physics::SummaryAccumulator, the simulator's code.
// All of it goes through ArmBridge: its limits, rate limits, watchdog and e-stop stay in force.
// A scene the arm is not (check_scene) is refused before anything moves; an e-stop, a fault or
// a stop during an episode is answered "retry later" (not the candidate's fault).
// No DDS: the caller owns the loop thread and publishes through `on_cycle`.

#include "imp/arm_bridge/arm_bridge.hpp"
#include "imp/arm_bridge/fixed_rate_loop.hpp"
#include "imp/arm_bridge/trajectory_run.hpp"
#include "imp/physics/episode_worker.hpp"
#include "imp/physics/scene.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace imp::arm_bridge {

struct HardwareEpisodeOptions {
  std::string commander_id = "learner";  // the episodes' commands come from this id (allowed)
  double homing_speed = 0.5;             // rad/s, joint space, at most each velocity_limit
  double settle_s = 0.3;                 // s at the start posture before the episode, at least
  double max_settle_s = 3.0;             // s: the gains' rate limit is waited for up to this
  double idle_hold_s = 5.0;              // s: after the last episode the posture is held this
                                         // long, then the arm is deactivated (torque off)
  double dimension_tolerance = 1e-3;     // relative: link lengths and masses, pedestal height
};

/// Why `scene` is not the arm `arm` (the scene the arm was identified as) driven by `config`,
/// or "": one learner arm and no other arm, the same joint count, links and pedestal within
/// the tolerance, the same gravity, the control period of the bridge, torque_pid joints with
/// ki 0 (the bridge's impedance has no integrator), no partner (nothing on the real arm renders
/// one), start posture inside the configured limits with their margin.
std::string check_scene(const physics::Scene& scene, const physics::Scene& arm,
                        const BridgeConfig& config, double dimension_tolerance = 1e-3);

class HardwareEpisodes {
 public:
  using OnCycle = std::function<void(const StateSample&)>;
  /// `bridge` configured; `loop` at the bridge's rate; `stop` (may be null) ends an episode.
  HardwareEpisodes(ArmBridge& bridge, FixedRateLoop& loop, physics::Scene arm,
                   HardwareEpisodeOptions options, const std::atomic<bool>* stop, OnCycle on_cycle);

  std::string check(const physics::Scene& scene) const;
  physics::EpisodeOutcome run(const physics::EpisodeJob& job);
  /// One cycle while no episode runs: hold the last start posture for idle_hold_s, then
  /// deactivate once; afterwards the bridge just reads (inactive).
  const StateSample& idle_cycle();

  struct Timing {  // of the last run, s (for logs and the tests)
    double homing_s = 0, settle_s = 0, episode_s = 0;
    std::uint64_t overruns = 0;
  };
  const Timing& last_timing() const { return timing_; }

 private:
  struct Gains {
    std::vector<double> kp, kd, torque_limit;
  };
  TrajectoryRecord drive(const std::vector<double>& reference, const std::vector<double>& qd_reference,
                         std::size_t cycles, const Gains& gains,
                         std::function<void(std::size_t, const StateSample&, std::vector<double>&,
                                            std::vector<double>&)> gains_at = {});
  std::string unavailable() const;

  ArmBridge& bridge_;
  FixedRateLoop& loop_;
  physics::Scene arm_;
  HardwareEpisodeOptions options_;
  const std::atomic<bool>* stop_;
  OnCycle on_cycle_;
  std::uint64_t sequence_ = 1;
  Timing timing_;
  // The idle hold after an episode.
  std::vector<double> hold_q_;
  Gains hold_gains_;
  double idle_since_s_ = -1.0;
  bool deactivated_ = true;
};

}  // namespace imp::arm_bridge
