#pragma once
// The bridge's safety and control layer (DESIGN.md, "Arm bridge"): the only path from
// commands to the servos. It drives an ArmDriver, one cycle at a time, and knows no DDS and no
// serial port; time comes in as an argument, so that tests run it without a clock.
//
// Lifecycle (after ros2_control): unconfigured -> configure() -> inactive (reading, torque off)
// -> an allowed command with request = activate -> active -> fault (hardware error, lost link;
// restart to clear) or estop (release -> inactive). The rules, each with its own unit test
// (tests/unit/arm_bridge/bridge/), are listed in docs/arm-bridge.md, "Safety rules".
//
// Threading: not thread-safe; the owner calls everything from its control-loop thread.

#include "imp/arm_bridge/arm_driver.hpp"
#include "imp/arm_bridge/bridge_config.hpp"
#include "imp/arm_bridge/live_types.hpp"
#include "imp/arm_bridge/servo_gains.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace imp::arm_bridge {

class ArmBridge {
 public:
  ArmBridge(BridgeConfig config, ArmDriver& driver);

  /// unconfigured -> inactive: the driver writes the mode, the limits and the Bus Watchdog with
  /// torque off. Returns "" or what failed (the bridge stays unconfigured).
  std::string configure();

  /// Inputs, checked and counted (unknown commander, stale sequence, invalid content); they act
  /// in the next cycle(). `now_s` is the control loop's clock.
  void command(const ImpedanceCommand& c, double now_s);
  void setpoint(const Setpoint& s, double now_s);
  void estop(const EStop& e);
  /// SIGINT/SIGTERM: torque off now (not at the next cycle), lifecycle estop.
  void stop(const std::string& why);

  /// One control cycle at time `now_s`: apply a pending e-stop (torque off before anything
  /// else), read the servos, check faults and the watchdog, compute and write the goals.
  const StateSample& cycle(double now_s);
  void add_overruns(std::uint64_t n) { counters_.overruns += n; }

  Lifecycle lifecycle() const { return lifecycle_; }
  const StateSample& state() const { return sample_; }
  StatusReport status() const;
  const BridgeConfig& config() const { return config_; }
  /// The gains after clamp and rate limit, N m/rad and N m s/rad ...
  const std::vector<double>& applied_kp() const { return applied_kp_; }
  const std::vector<double>& applied_kd() const { return applied_kd_; }
  /// ... and what the controller used in the last cycle (after the activation ramp).
  const std::vector<double>& effective_kp() const { return effective_kp_; }
  const std::vector<double>& effective_kd() const { return effective_kd_; }
  double ramp_progress() const { return ramp_; }

 private:
  enum class Gate { accepted, unknown, stale };
  Gate gate(const std::string& commander, std::uint64_t sequence);
  bool valid_vector(const std::vector<double>& v, bool allow_empty, bool non_negative) const;
  void torque_off(Lifecycle next, const std::string& why);
  void fault(const std::string& why);
  void activate(double now_s, const ArmReading& r);
  void control(double now_s, double dt, const ArmReading& r);
  std::vector<double> reference_target(double now_s) const;

  BridgeConfig config_;
  ArmDriver& driver_;
  ServoGainScale scale_;
  std::size_t n_;
  Lifecycle lifecycle_ = Lifecycle::unconfigured;

  // Inputs waiting for the next cycle.
  bool estop_engaged_ = false;   // latched until released
  bool estop_applied_ = false;   // the torque-off of the present engagement was done
  Request request_ = Request::none;
  std::string estop_operator_;

  // What the last accepted command asked for.
  std::vector<double> want_kp_, want_kd_, want_tau_, want_q_, want_qd_;
  bool have_target_ = false;
  double ref_period_ = 0.0, ref_start_ = 0.0;
  std::vector<double> reference_;  // rows x joints
  double last_valid_s_ = 0.0;
  std::map<std::string, std::uint64_t> last_sequence_;

  // What the controller applies (rate-limited, ramped, limited).
  std::vector<double> applied_kp_, applied_kd_, effective_kp_, effective_kd_, applied_q_;
  double activated_s_ = 0.0, ramp_ = 0.0, last_cycle_s_ = -1.0;
  bool holding_ = false;
  std::vector<double> hold_q_;
  int failed_reads_ = 0;

  StateSample sample_;
  Counters counters_;
  std::vector<std::string> faults_;
  std::string last_error_;
};

/// Names of the set bits of a Hardware Error Status byte, e.g. "overload, overheating".
std::string hardware_error_names(std::uint8_t bits);

}  // namespace imp::arm_bridge
