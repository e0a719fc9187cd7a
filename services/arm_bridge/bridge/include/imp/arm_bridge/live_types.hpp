#pragma once
// The live contract (idl/live.idl) as plain structs, so that the bridge's logic needs no DDS
// headers: the DDS glue (live_node) converts between these and the generated types.
// Units are those of live.idl: rad, rad/s, N m, N m/rad, N m s/rad, s.

#include <cstdint>
#include <string>
#include <vector>

namespace imp::arm_bridge {

// The bridge's state machine, after ros2_control's hardware lifecycle.
enum class Lifecycle : std::uint8_t {
  unconfigured = 0,  // the servos have not been set up yet
  inactive = 1,      // reading the state, torque off
  active = 2,        // torque on, the controller drives the arm
  fault = 3,         // a hardware error or the lost link stopped the arm (restart to clear)
  estop = 4,         // the e-stop stopped the arm (release, then activate again)
};
const char* to_string(Lifecycle s);

enum class Request : std::uint8_t { none = 0, activate = 1, deactivate = 2 };

// ArmState.fault_flags (live.idl): the Hardware Error Status bits of any joint, then ours.
namespace fault_bit {
inline constexpr std::uint32_t hardware_mask = 0xFF;
inline constexpr std::uint32_t read_failure = 1u << 8;
inline constexpr std::uint32_t link_lost = 1u << 9;
inline constexpr std::uint32_t watchdog_hold = 1u << 10;
inline constexpr std::uint32_t watchdog_off = 1u << 11;
inline constexpr std::uint32_t estop = 1u << 12;
inline constexpr std::uint32_t limit_clamp = 1u << 13;
}  // namespace fault_bit

struct ImpedanceCommand {
  std::string commander_id;
  std::uint64_t sequence = 0;
  std::int64_t time_ns = 0;
  Request request = Request::none;
  std::vector<double> kp;            // N m/rad per joint
  std::vector<double> kd;            // N m s/rad per joint
  std::vector<double> torque_limit;  // N m per joint
  std::vector<double> q_target;      // rad; empty: keep the present target
  std::vector<double> qd_target;     // rad/s; empty: zero
  double reference_period = 0.0;     // s between rows of q_reference; 0: none
  std::vector<double> q_reference;   // rows x joints, rad; row 0 = the cycle it is accepted
};

struct Setpoint {
  std::string commander_id;
  std::uint64_t sequence = 0;
  std::int64_t time_ns = 0;
  std::vector<double> q;   // rad
  std::vector<double> qd;  // rad/s; empty: zero
};

struct EStop {
  std::string operator_id;
  bool engage = true;
  std::string reason;
};

// What one cycle measured and did (ArmState).
struct StateSample {
  std::uint64_t sequence = 0;
  std::uint64_t cycle = 0;
  double time_s = 0.0;  // the loop's clock when the state was read
  Lifecycle lifecycle = Lifecycle::unconfigured;
  bool torque_enabled = false;
  std::vector<double> q, qd, effort, q_target;
  std::uint32_t fault_flags = 0;
};

struct Counters {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  std::uint64_t read_failures = 0;
  std::uint64_t commands_accepted = 0;
  std::uint64_t commands_unknown = 0;
  std::uint64_t commands_stale = 0;
  std::uint64_t commands_invalid = 0;
  std::uint64_t watchdog_holds = 0;
  std::uint64_t clamps = 0;
};

// ArmStatus, less the ids and the time, which the glue adds.
struct StatusReport {
  Lifecycle lifecycle = Lifecycle::unconfigured;
  std::vector<std::string> faults;  // by name
  std::string last_error;
  std::string estop_operator;
  double ramp_progress = 0.0;
  Counters counters;
};

}  // namespace imp::arm_bridge
