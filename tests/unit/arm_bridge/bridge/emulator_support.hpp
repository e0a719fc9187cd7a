#pragma once
// The emulator on a real pseudo-terminal, in this process (its own thread), for the bridge's
// integration tests: the bridge's side uses the real serial port and codec (DynamixelArm).

#include "omx_config.hpp"
#include "imp/arm_emulator/emulator_server.hpp"
#include "imp/physics/scene_file.hpp"

#include <memory>
#include <string>

namespace imp::arm_bridge::testing {

inline std::unique_ptr<arm_emulator::EmulatorServer> start_emulator(arm_emulator::Faults faults = {}) {
  arm_emulator::EmulatorConfig ec;
  ec.scene = physics::load_scene(source_file("deploy/scenes/openmanipulator-x.json"));
  ec.ids = {1, 2, 3};
  ec.baud = 1000000;
  ec.return_delay_us = 0;
  ec.faults = faults;
  auto server = std::make_unique<arm_emulator::EmulatorServer>(ec);
  server->start();
  return server;
}

}  // namespace imp::arm_bridge::testing
