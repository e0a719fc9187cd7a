// imp-physics --role live: the scene's learner arm in real time behind the live contract
// (idl/live.idl). DDS glue only: physics::LiveArm (the servos in simulation) under the same
// arm_bridge::ArmBridge logic and the same DDS loop (arm_bridge::run_live) as imp-arm-bridge,
// configured by the same kind of file, so that nothing on the live topics tells them apart.
// With --trajectory the scene's partner follows the trajectory's lemniscate and its state goes
// out on imp/arm/partner every cycle (a real arm has no partner model, so the bridge has none).
#include "imp/physics/live_role.hpp"

#include "imp/arm_bridge/arm_bridge.hpp"
#include "imp/arm_bridge/bridge_config.hpp"
#include "imp/arm_bridge/live_node.hpp"
#include "imp/arm_bridge/ros2_joint_states.hpp"
#include "imp/common/json_config.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/live_arm.hpp"
#include "imp/physics/scene_file.hpp"

#include <CLI/CLI.hpp>
#include <imp/msg/livePubSubTypes.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <optional>

namespace imp::physics {

namespace {

std::vector<double> xyz(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

msg::PartnerState partner_message(const LivePartner& p, const std::string& arm_id,
                                  std::uint64_t sequence) {
  msg::PartnerState m;
  m.arm_id(arm_id);
  m.sequence_number(sequence);
  m.time_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                std::chrono::system_clock::now().time_since_epoch())
                .count());
  m.sim_time(p.time);
  m.kind(static_cast<std::uint8_t>(p.kind));
  m.position(xyz(p.position));
  m.velocity(xyz(p.velocity));
  m.path(xyz(p.path));
  m.anchor(xyz(p.anchor));
  m.force(xyz(p.force));
  m.spring_energy(p.spring_energy);
  return m;
}

}  // namespace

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
  std::string role = "live", scene_file, arm_config, trajectory_file;
  LiveArmOptions arm_options;
  std::uint64_t max_cycles = 0;
  app.add_option("--role", role, "live (this role); without --role imp-physics is an episode worker")
      ->check(CLI::IsMember({"live"}));
  app.add_option("--scene", scene_file, "Scene file; its learner arm is the live arm")->required();
  app.add_option("--arm-config", arm_config, "Arm configuration (docs/arm-bridge.md); serial "
                                             "fields are ignored")->required();
  app.add_option("--trajectory", trajectory_file,
                 "Trajectory spec whose partner lemniscate the scene's spring_to_path partner "
                 "follows (looped for as long as the role runs); its state goes out on "
                 "imp/arm/partner. Without it there is no partner");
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
  std::optional<gen::Lemniscate> path;
  try {
    cfg = arm_bridge::load_bridge_config(arm_config);
    scene = load_scene(scene_file);
    if (!trajectory_file.empty()) {
      const gen::TrajectorySpec spec = gen::load_trajectory_spec(trajectory_file);
      const auto* lemniscate = std::get_if<gen::LemniscateSpec>(&spec.partner.kind);
      if (!lemniscate) {
        std::cerr << "imp-physics: " << trajectory_file << ": $.partner.type: expected "
                  << "lemniscate (the live partner follows a path)\n";
        return 2;
      }
      if (scene.partner.type != PartnerType::spring_to_path) {
        std::cerr << "imp-physics: " << scene_file << ": $.partner.type: expected "
                  << "spring_to_path for --trajectory, got " << to_string(scene.partner.type)
                  << "\n";
        return 2;
      }
      path.emplace(*lemniscate);
    }
  } catch (const config::ConfigError& e) {
    std::cerr << "imp-physics: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "imp-physics: " << trajectory_file << ": " << e.what() << "\n";
    return 2;
  }
  if (path) {
    arm_options.partner_path = [&path](double t, Eigen::Vector3d& p, Eigen::Vector3d& v) {
      p = path->position(t);
      v = path->velocity(t);
    };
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
    std::unique_ptr<dds::Writer<msg::PartnerStatePubSubType, msg::PartnerState>> partner;
    if (path) {
      partner = std::make_unique<dds::Writer<msg::PartnerStatePubSubType, msg::PartnerState>>(
          rt.node(), dds::topic::arm_partner, dds::TopicKind::sample);
      rt.log().info("partner: spring_to_path (k {} N/m, body {} kg) on the lemniscate of {}; "
                    "state on {}", scene.partner.stiffness, scene.partner.body.mass,
                    trajectory_file, dds::topic::arm_partner);
      run.after_cycle = [&partner, &arm, &cfg](const arm_bridge::StateSample& s, std::int64_t) {
        partner->write(partner_message(arm.partner(), cfg.arm_id, s.sequence));
      };
    }
    std::unique_ptr<ros2::JointStatePublisher> joint_states;
    if (arm_bridge::ros2_joint_states_wanted(ros2)) {
      joint_states = arm_bridge::add_ros2_joint_states(rt, cfg, run);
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
