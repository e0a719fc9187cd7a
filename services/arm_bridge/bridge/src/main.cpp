// imp-arm-bridge: ROBOTIS X-series servos (DYNAMIXEL Protocol 2.0 on a serial port) behind the
// live contract (idl/live.idl). Thin glue: the configuration file, a DynamixelArm, the
// ArmBridge logic and the shared DDS loop (live_node); with --worker, an episode worker of kind
// "hardware" for learners instead (worker_mode). docs/arm-bridge.md has the whole story.
#include "imp/arm_bridge/arm_bridge.hpp"
#include "imp/arm_bridge/bridge_config.hpp"
#include "imp/arm_bridge/live_node.hpp"
#include "imp/arm_bridge/ros2_joint_states.hpp"
#include "imp/common/teardown_watchdog.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dynamixel/dynamixel_arm.hpp"
#include "imp/physics/scene_file.hpp"
#include "worker_mode.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <iostream>
#include <memory>

int main(int argc, char** argv) {
  CLI::App app{
      "imp-arm-bridge: drives DYNAMIXEL X-series servos (servo_pd or host_torque impedance) and "
      "speaks imp/arm/state, command, setpoint, estop and status. Torque stays off until an "
      "allowed commander sends an ImpedanceCommand with request = activate."};
  imp::dds::ServiceOptions options;
  imp::dds::add_service_options(app, options);
  std::string arm_config, device;
  std::uint64_t max_cycles = 0;
  app.add_option("--arm-config", arm_config, "The bridge's JSON configuration (docs/arm-bridge.md)")
      ->required();
  app.add_option("--device", device, "Serial device, overriding serial.device (e.g. the emulator's pty)");
  app.add_option("--cycles", max_cycles, "Stop after this many control cycles (0: run until stopped)");
  bool worker = false;
  std::string scene_file;
  imp::arm_bridge::HardwareEpisodeOptions episodes;
  app.add_flag("--worker", worker,
               "Be an episode worker (kind \"hardware\", 1 slot) for learners instead of taking "
               "imp/arm/command: each candidate homes slowly, runs in real time, returns the "
               "simulator's summary fields (docs/arm-bridge.md, \"Learning on the arm\")");
  app.add_option("--scene", scene_file,
                 "--worker: the scene this arm is (its dimensions); requests for other arms are "
                 "refused")->check(CLI::ExistingFile);
  app.add_option("--commander", episodes.commander_id,
                 "--worker: the commander id of the episodes' commands (in allowed_commanders)")
      ->capture_default_str();
  app.add_option("--homing-speed", episodes.homing_speed, "--worker: rad/s towards the start posture")
      ->check(CLI::Range(0.01, 3.0))->capture_default_str();
  app.add_option("--settle", episodes.settle_s, "--worker: s held at the start posture, at least")
      ->check(CLI::Range(0.0, 10.0))->capture_default_str();
  app.add_option("--idle-hold", episodes.idle_hold_s,
                 "--worker: s the posture is held after the last episode, then torque off")
      ->check(CLI::Range(0.0, 3600.0))->capture_default_str();
  bool ros2 = false;
  app.add_flag("--ros2", ros2, "Also publish the state as ROS 2 sensor_msgs/JointState on "
                               "rt/joint_states (/joint_states in ROS 2; docs/ros2.md); "
                               "IMP_ROS2=1 does the same. Not with --worker");
  if (auto code = imp::dds::parse_service_command_line(app, argc, argv)) return *code;

  imp::arm_bridge::BridgeConfig cfg;
  try {
    cfg = imp::arm_bridge::load_bridge_config(arm_config);
  } catch (const imp::config::ConfigError& e) {
    std::cerr << "imp-arm-bridge: " << e.what() << "\n";
    return 2;
  }
  if (!device.empty()) cfg.device = device;
  if (worker && ros2) {
    std::cerr << "imp-arm-bridge: --ros2 is for the live loop, not --worker\n";
    return 2;
  }
  imp::physics::Scene arm_scene;
  if (worker) {
    if (scene_file.empty()) {
      std::cerr << "imp-arm-bridge: --worker needs --scene FILE (the scene this arm is)\n";
      return 2;
    }
    const auto& allowed = cfg.allowed_commanders;
    if (std::find(allowed.begin(), allowed.end(), episodes.commander_id) == allowed.end()) {
      std::cerr << "imp-arm-bridge: " << arm_config << ": $.allowed_commanders: expected it to "
                << "contain the worker's commander '" << episodes.commander_id << "'\n";
      return 2;
    }
    try {
      arm_scene = imp::physics::load_scene(scene_file);
    } catch (const imp::config::ConfigError& e) {
      std::cerr << "imp-arm-bridge: " << e.what() << "\n";
      return 2;
    }
    if (arm_scene.learner().joints.size() != cfg.joints.size()) {
      std::cerr << "imp-arm-bridge: " << arm_config << ": $.joints: expected "
                << arm_scene.learner().joints.size() << " joints (the learner arm of "
                << scene_file << "), got " << cfg.joints.size() << "\n";
      return 2;
    }
  }

  try {
    imp::dds::ServiceRuntime rt(worker ? "hardware" : "arm-bridge", options);
    imp::dynamixel::DynamixelArmConfig dc;
    dc.device = cfg.device;
    dc.baud = cfg.baud;
    dc.latency_timer_ms = cfg.latency_timer_ms;
    dc.return_delay_us = cfg.return_delay_us;
    dc.ids.clear();
    for (const auto& j : cfg.joints) dc.ids.push_back(static_cast<std::uint8_t>(j.servo_id));
    std::unique_ptr<imp::dynamixel::DynamixelArm> arm;
    try {
      arm = std::make_unique<imp::dynamixel::DynamixelArm>(dc);
    } catch (const std::exception& e) {
      rt.log().error("cannot open the servos: {}", e.what());
      return 1;
    }
    imp::arm_bridge::ArmBridge bridge(cfg, *arm);
    const std::string err = bridge.configure();
    if (!err.empty()) {
      rt.log().error("configuring the servos on {} failed: {}", cfg.device, err);
      return 1;
    }
    rt.log().info("arm {}: {} servos on {} at {} bit/s, {} at {} Hz; inactive (torque off) until "
                  "activated", cfg.arm_id, cfg.joints.size(), cfg.device, cfg.baud,
                  cfg.mode == imp::arm_bridge::DriveMode::servo_pd ? "servo_pd" : "host_torque",
                  cfg.control_rate_hz);
    if (worker) {
      rt.log().info("episode worker (kind hardware, 1 slot) for scene {}, commander '{}'",
                    arm_scene.name, episodes.commander_id);
      const int code = imp::arm_bridge::run_worker(rt, bridge, arm_scene, episodes);
      // The servos are left torque-off by ~ArmBridge before the DDS teardown, which may hang
      // (teardown_watchdog.hpp): that must not change the exit status.
      imp::set_teardown_exit_status(code);
      return code;
    }
    imp::arm_bridge::LiveRunOptions run;
    run.max_cycles = max_cycles;
    std::unique_ptr<imp::ros2::JointStatePublisher> joint_states;
    if (imp::arm_bridge::ros2_joint_states_wanted(ros2)) {
      joint_states = imp::arm_bridge::add_ros2_joint_states(rt, cfg, run);
    }
    const auto result = imp::arm_bridge::run_live(rt, bridge, *rt.stop_flag(), run);
    rt.log().info("arm {}: {} cycles, {} overruns", cfg.arm_id, result.cycles, result.overruns);
    imp::set_teardown_exit_status(0);
    return 0;
  } catch (const imp::config::ConfigError& e) {
    std::cerr << "imp-arm-bridge: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-arm-bridge: " << e.what() << "\n";
    return 1;
  }
}
