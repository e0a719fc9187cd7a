#pragma once
// imp-arm-bridge --worker: the bridge as an episode worker of kind "hardware" with one slot
// (docs/arm-bridge.md, "Learning on the arm"). Glue only: physics::WorkerNode (the requests,
// results and handshake imp-physics uses), physics::EpisodeWorker with the arm as its backend
// (arm_bridge::HardwareEpisodes), and the live topics (state, status, e-stop) every cycle.

#include "imp/arm_bridge/arm_bridge.hpp"
#include "imp/arm_bridge/hardware_episodes.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/physics/scene.hpp"

namespace imp::arm_bridge {

/// Runs until the runtime is stopped; returns the exit code.
int run_worker(dds::ServiceRuntime& rt, ArmBridge& bridge, const physics::Scene& arm,
               const HardwareEpisodeOptions& options);

}  // namespace imp::arm_bridge
