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

namespace imp::arm_bridge {

struct LiveRunOptions {
  std::uint64_t max_cycles = 0;  // 0: until stopped
  double status_period_s = 0.1;
  /// Called after every cycle with the sample just published (e.g. the live role's extras).
  std::function<void(const StateSample&)> after_cycle;
};

struct LiveRunResult {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
};

/// Runs until `stop` is true (or max_cycles). The bridge must be configured.
LiveRunResult run_live(dds::ServiceRuntime& rt, ArmBridge& bridge, const std::atomic<bool>& stop,
                       const LiveRunOptions& options = {});

}  // namespace imp::arm_bridge
