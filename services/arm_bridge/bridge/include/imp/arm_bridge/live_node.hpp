#pragma once
// The live contract's DDS glue (idl/live.idl), shared by imp-arm-bridge and imp-physics' live
// role, so that both speak exactly the same topics, types and QoS: a fixed-rate loop that takes
// imp/arm/command, imp/arm/setpoint and imp/arm/estop addressed to its arm, runs one
// ArmBridge cycle and publishes imp/arm/state every cycle and imp/arm/status at 10 Hz and on
// every change of lifecycle. On stop (SIGINT/SIGTERM) the torque goes off before it returns.

#include "imp/arm_bridge/arm_bridge.hpp"
#include "imp/dds/service_runtime.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace imp::arm_bridge {

struct LiveRunOptions {
  std::uint64_t max_cycles = 0;  // 0: until stopped
  double status_period_s = 0.1;
  /// Called after every cycle with the sample just published (e.g. the live role's extras) and
  /// the wall-clock time it was stamped with on imp/arm/state (ns since the Unix epoch), so that
  /// every topic derived from the sample carries the same stamp.
  std::function<void(const StateSample&, std::int64_t time_ns)> after_cycle;
};

/// The wall clock, ns since the Unix epoch: the stamp of imp/arm/state and what derives from it.
std::int64_t wall_clock_ns();

struct LiveRunResult {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
};

/// The live topics of one arm, for a loop its owner runs (run_live below, or the episode
/// worker's loop): inputs taken into the bridge, every cycle's state and the status published.
/// Call everything from the control-loop thread.
class LiveNode {
 public:
  /// `service_heartbeat`: also publish imp/service/status ("busy" when active) every 0.5 s;
  /// false where the owner publishes it itself (the episode worker, with its slots).
  LiveNode(dds::ServiceRuntime& rt, ArmBridge& bridge, double status_period_s = 0.1,
           bool service_heartbeat = true);
  ~LiveNode();
  LiveNode(const LiveNode&) = delete;
  LiveNode& operator=(const LiveNode&) = delete;

  /// E-stops for this arm (or "*") always; commands and setpoints only when `commands`
  /// (an episode worker drives the arm itself and ignores them, counted in ignored()).
  void take_inputs(double now_s, bool commands);
  /// After a cycle: the state (stamped `time_ns`), the status on a lifecycle or error change
  /// and every period.
  void published(const StateSample& sample, double now_s, std::int64_t time_ns);
  /// On stop: torque off (when `stopped`), the last status, acknowledged.
  void finish(bool stopped);
  std::uint64_t ignored() const { return ignored_; }

 private:
  struct Endpoints;
  void publish_status();
  void note_ignored(const Counters& before, const std::string& who, double now);
  dds::ServiceRuntime& rt_;
  ArmBridge& bridge_;
  double status_period_s_;
  bool service_heartbeat_;
  std::unique_ptr<Endpoints> endpoints_;
  Lifecycle last_lifecycle_;
  std::string last_error_;
  double next_status_s_ = 0.0, next_service_s_ = 0.0, next_ignored_log_s_ = 0.0;
  std::uint64_t ignored_ = 0;
};

/// Runs until `stop` is true (or max_cycles). The bridge must be configured.
LiveRunResult run_live(dds::ServiceRuntime& rt, ArmBridge& bridge, const std::atomic<bool>& stop,
                       const LiveRunOptions& options = {});

}  // namespace imp::arm_bridge
