#include "imp/arm_bridge/trajectory_run.hpp"

namespace imp::arm_bridge {

TrajectoryRecord run_trajectory(ArmBridge& bridge, FixedRateLoop& loop, const TrajectoryRequest& req,
                                const std::atomic<bool>* stop) {
  return run_trajectory(bridge, loop, req, stop, [](const StateSample&) {});
}

}  // namespace imp::arm_bridge
