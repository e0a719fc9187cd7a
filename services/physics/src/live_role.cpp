// imp-physics --role live: the scene's learner arm in real time behind the live contract
// (idl/live.idl). DDS glue only: physics::LiveArm (the servos in simulation) under the same
// arm_bridge::ArmBridge logic and the same DDS loop (arm_bridge::run_live) as imp-arm-bridge,
// configured by the same kind of file, so that nothing on the live topics tells them apart.
#include "imp/physics/live_role.hpp"

#include "imp/arm_bridge/arm_bridge.hpp"
#include "imp/arm_bridge/bridge_config.hpp"
#include "imp/arm_bridge/live_node.hpp"
#include "imp/common/json_config.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/physics/live_arm.hpp"
#include "imp/physics/scene_file.hpp"
#include "imp/ros2/joint_state_publisher.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>

namespace imp::physics {

bool is_live_role(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--role" && std::string(argv[i + 1]) == "live") return true;
  }
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--role=live") return true;
  }
  return false;
}

int run_live_role(int argc, char** argv) {
  CLI::App app{
      "imp-physics --role live: steps a scene's learner arm in real time at the control rate and "
      "speaks the live contract (imp/arm/state, command, setpoint, estop, status) exactly as "
      "imp-arm-bridge does; the same arm configuration file sets its limits and safety rules"};
  dds::ServiceOptions options;
  dds::add_service_options(app, options);
  std::string role = "live", scene_file, arm_config;
  LiveArmOptions arm_options;
  std::uint64_t max_cycles = 0;
  app.add_option("--role", role, "live (this role); without --role imp-physics is an episode worker")
      ->check(CLI::IsMember({"live"}));
  app.add_option("--scene", scene_file, "Scene file; its learner arm is the live arm")->required();
  app.add_option("--arm-config", arm_config, "Arm configuration (docs/arm-bridge.md); serial "
                                             "fields are ignored")->required();
  app.add_option("--physics-dt", arm_options.physics_dt, "Physics step, s")
      ->check(CLI::Range(1e-5, 0.01))->capture_default_str();
  app.add_option("--cycles", max_cycles, "Stop after this many control cycles (0: until stopped)");
  bool ros2 = false;
  app.add_flag("--ros2", ros2, "Also publish the state as ROS 2 sensor_msgs/JointState on "
                               "rt/joint_states (/joint_states in ROS 2; docs/ros2.md); "
                               "IMP_ROS2=1 does the same");
  if (auto code = dds::parse_service_command_line(app, argc, argv)) return *code;

  arm_bridge::BridgeConfig cfg;
  Scene scene;
  try {
    cfg = arm_bridge::load_bridge_config(arm_config);
    scene = load_scene(scene_file);
  } catch (const config::ConfigError& e) {
    std::cerr << "imp-physics: " << e.what() << "\n";
    return 2;
  }
  arm_options.control_period = cfg.period_s();
  arm_options.torque_constant = cfg.torque_constant;
  try {
    LiveArm arm(scene, arm_options);
    if (arm.joints() != cfg.joints.size()) {
      std::cerr << "imp-physics: " << arm_config << ": $.joints: expected " << arm.joints()
                << " joints (the learner arm of " << scene_file << "), got " << cfg.joints.size()
                << "\n";
      return 2;
    }
    dds::ServiceRuntime rt("physics", options);
    arm_bridge::ArmBridge bridge(cfg, arm);
    const std::string err = bridge.configure();
    if (err.empty()) {
      rt.log().info("live arm {}: scene {} ({} joints), {} at {} Hz, physics step {} s; inactive "
                    "(torque off) until activated", cfg.arm_id, scene.name, arm.joints(),
                    cfg.mode == arm_bridge::DriveMode::servo_pd ? "servo_pd" : "host_torque",
                    cfg.control_rate_hz, arm_options.physics_dt);
    } else {
      rt.log().error("live arm {}: {}", cfg.arm_id, err);
      return 1;
    }
    arm_bridge::LiveRunOptions run;
    run.max_cycles = max_cycles;
    const char* ros2_env = std::getenv("IMP_ROS2");
    std::unique_ptr<ros2::JointStatePublisher> joint_states;
    if (ros2 || (ros2_env && std::string(ros2_env) == "1")) {
      std::vector<std::string> names;
      for (const auto& j : cfg.joints) names.push_back(j.name);
      joint_states = std::make_unique<ros2::JointStatePublisher>(rt.node(), names);
      rt.log().info("ROS 2: publishing sensor_msgs/JointState on /joint_states (DDS rt/joint_states, "
                    "domain {})", options.dds.domain);
      run.after_cycle = [&joint_states](const arm_bridge::StateSample& s) {
        const auto now = std::chrono::system_clock::now().time_since_epoch();
        joint_states->publish(s.q, s.qd, s.effort,
                              std::chrono::duration_cast<std::chrono::nanoseconds>(now).count());
      };
    }
    const auto result = arm_bridge::run_live(rt, bridge, *rt.stop_flag(), run);
    rt.log().info("live arm {}: {} cycles, {} overruns, {} s simulated", cfg.arm_id,
                  result.cycles, result.overruns, arm.time());
    return 0;
  } catch (const config::ConfigError& e) {
    std::cerr << "imp-physics: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-physics: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace imp::physics
