#pragma once
// The OpenMANIPULATOR-X example configuration of the bridge, for the tests that run it on the
// emulator or the live arm.

#include "imp/arm_bridge/bridge_config.hpp"
#include "imp/physics/scene_file.hpp"

#include <string>

namespace imp::arm_bridge::testing {

inline std::string source_file(const std::string& relative) {
  return std::string(IMP_SOURCE_DIR) + "/" + relative;
}

/// The OpenMANIPULATOR-X configuration of the bridge (ids 1..3, servo_pd unless changed).
inline BridgeConfig omx_config(DriveMode mode = DriveMode::servo_pd) {
  BridgeConfig c = load_bridge_config(source_file("services/arm_bridge/bridge/config/openmanipulator-x.json"));
  c.mode = mode;
  // This machine is shared and loaded: a longer Bus Watchdog so that a stalled cycle of the test
  // process cannot trip it (the tests of the watchdog itself set their own).
  c.bus_watchdog_s = 0.5;
  return c;
}

}  // namespace imp::arm_bridge::testing
