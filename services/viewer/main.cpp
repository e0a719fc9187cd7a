// imp-viewer: the live arm in a browser and in Foxglove. DDS glue only: reads imp/arm/state
// and imp/arm/partner, turns each sample into the viewer's channels (view_messages) and hands
// them to the WebSocket server (ws_server), which also serves the page (web/) and three.js
// over HTTP.
#include "imp/common/json_config.hpp"
#include "imp/common/teardown_watchdog.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/scene_file.hpp"
#include "imp/viewer/view_messages.hpp"
#include "imp/viewer/ws_server.hpp"

#include <CLI/CLI.hpp>
#include <imp/msg/livePubSubTypes.h>
#include <sys/stat.h>

#include <chrono>
#include <iostream>

namespace imp::viewer {
extern const char* const live_idl_text;  // idl/live.idl, embedded at build time

namespace {

std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

ArmStateView view_of(const msg::ArmState& m) {
  ArmStateView v;
  v.arm_id = m.arm_id().to_string();
  v.sequence_number = m.sequence_number();
  v.time_ns = m.time_ns();
  v.cycle = m.cycle();
  v.mode = m.mode();
  v.lifecycle = m.lifecycle();
  v.torque_enabled = m.torque_enabled();
  v.q = m.q();
  v.qd = m.qd();
  v.effort = m.effort();
  v.q_target = m.q_target();
  v.force = m.force();
  v.fault_flags = m.fault_flags();
  return v;
}

PartnerStateView view_of(const msg::PartnerState& m) {
  PartnerStateView v;
  v.arm_id = m.arm_id().to_string();
  v.sequence_number = m.sequence_number();
  v.time_ns = m.time_ns();
  v.sim_time = m.sim_time();
  v.kind = m.kind();
  v.position = m.position();
  v.velocity = m.velocity();
  v.path = m.path();
  v.anchor = m.anchor();
  v.force = m.force();
  v.spring_energy = m.spring_energy();
  return v;
}

// The sample as it travels in DDS: encapsulation header + classic CDR.
template <class PubSub, class Data>
std::string cdr_of(Data& m) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  if (!type.serialize(&m, &payload)) return {};
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

bool is_dir(const std::string& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

enum ChannelId : std::uint32_t {
  scene_channel = 1,
  arm_channel = 2,
  state_cdr_channel = 3,
  partner_channel = 4,
  partner_cdr_channel = 5
};

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{
      "imp-viewer: serves the live arm (imp/arm/state, imp/arm/partner) over the Foxglove WebSocket protocol "
      "(foxglove.websocket.v1) and a 3-D page of its own over HTTP, on one port. Open "
      "http://ADDRESS:PORT/ in a browser, or connect Foxglove to ws://ADDRESS:PORT"};
  dds::ServiceOptions options;
  dds::add_service_options(app, options);
  std::string scene_file, trajectory_file, arm_filter;
  viewer::ServerOptions server;
  std::string web_dir = IMP_VIEWER_WEB_DIR, three_dir = IMP_VIEWER_THREE_DIR;
  app.add_option("--scene", scene_file, "Scene file: the arm's geometry (its learner arm is drawn)")
      ->required();
  app.add_option("--trajectory", trajectory_file,
                 "Trajectory spec whose partner path (e.g. the lemniscate) is drawn");
  app.add_option("--arm", arm_filter, "Only this arm_id (default: every arm on imp/arm/state)");
  app.add_option("--address", server.address, "Listen address (loopback by default)")
      ->capture_default_str();
  app.add_option("--port", server.port, "TCP port for HTTP and WebSocket (0: any free port)")
      ->capture_default_str();
  app.add_option("--max-clients", server.max_clients, "WebSocket clients at once")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--web-dir", web_dir, "The page's files")->capture_default_str();
  app.add_option("--three-dir", three_dir, "three.js (the npm package's directory)")
      ->capture_default_str();
  if (auto code = dds::parse_service_command_line(app, argc, argv)) return *code;

  physics::Scene scene;
  std::vector<Eigen::Vector3d> path;
  try {
    scene = physics::load_scene(scene_file);
    if (!trajectory_file.empty()) {
      const auto spec = gen::load_trajectory_spec(trajectory_file);
      path = gen::sample_trajectory(spec, physics::sampling_context(scene)).partner_position;
    }
  } catch (const config::ConfigError& e) {
    std::cerr << "imp-viewer: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "imp-viewer: " << trajectory_file << ": " << e.what() << "\n";
    return 2;
  }
  if (!is_dir(web_dir)) {
    std::cerr << "imp-viewer: --web-dir " << web_dir << ": not a directory\n";
    return 2;
  }

  try {
    dds::ServiceRuntime rt("viewer", options);
    if (!is_dir(three_dir)) {
      rt.log().warn("three.js not found in {} (run deploy/setup.sh, which runs npm ci in "
                    "tests/node-viewer): the page will not draw; Foxglove clients still work",
                    three_dir);
    }
    server.channels = {
        {scene_channel, "imp/viewer/scene", "json", "imp.viewer.Scene", viewer::scene_schema, "jsonschema"},
        {arm_channel, "imp/viewer/arm", "json", "imp.viewer.Arm", viewer::arm_schema, "jsonschema"},
        {state_cdr_channel, dds::topic::arm_state, "cdr", "imp::msg::ArmState", viewer::live_idl_text,
         "omgidl"},
        {partner_channel, "imp/viewer/partner", "json", "imp.viewer.Partner", viewer::partner_schema,
         "jsonschema"},
        {partner_cdr_channel, dds::topic::arm_partner, "cdr", "imp::msg::PartnerState",
         viewer::live_idl_text, "omgidl"},
    };
    server.http_roots = {{"/", web_dir}, {"/vendor/three/", three_dir}};
    server.log = [&rt](const std::string& line) { rt.log().info("{}", line); };
    viewer::ViewerServer ws(server);
    ws.publish_latched(scene_channel, viewer::scene_message(scene, path), wall_ns());

    dds::Reader<msg::ArmStatePubSubType, msg::ArmState> states(rt.node(), dds::topic::arm_state,
                                                              dds::TopicKind::sample);
    dds::Reader<msg::PartnerStatePubSubType, msg::PartnerState> partners(
        rt.node(), dds::topic::arm_partner, dds::TopicKind::sample);
    std::cout << "imp-viewer: http://" << server.address << ":" << ws.port()
              << "/  (Foxglove: ws://" << server.address << ":" << ws.port() << ")" << std::endl;
    rt.log().info("serving {} on {}:{}, page from {}", scene.name, server.address, ws.port(), web_dir);
    rt.publish_status("running");
    std::uint64_t received = 0, next_status = 0;
    while (!rt.stopping()) {
      for (msg::ArmState& m : states.wait_take(std::chrono::milliseconds(100))) {
        if (!arm_filter.empty() && m.arm_id().to_string() != arm_filter) continue;
        const std::uint64_t now = wall_ns();
        ws.publish(arm_channel, viewer::arm_message(scene, view_of(m)), now);
        ws.publish(state_cdr_channel, cdr_of<msg::ArmStatePubSubType>(m), now);
        ++received;
      }
      // The partner comes at the state's rate, on its own topic: whatever arrived meanwhile.
      for (msg::PartnerState& m : partners.take()) {
        if (!arm_filter.empty() && m.arm_id().to_string() != arm_filter) continue;
        const std::uint64_t now = wall_ns();
        ws.publish(partner_channel, viewer::partner_message(view_of(m)), now);
        ws.publish(partner_cdr_channel, cdr_of<msg::PartnerStatePubSubType>(m), now);
      }
      const std::uint64_t now = wall_ns();
      if (now >= next_status) {
        const auto st = ws.stats();
        rt.publish_status("running", static_cast<std::uint32_t>(st.clients), 0, received);
        next_status = now + 1000000000ull;
      }
    }
    const auto st = ws.stats();
    rt.log().info("stopping: {} states received, {} frames sent, {} dropped for slow clients",
                  received, st.sent, st.dropped);
    imp::set_teardown_exit_status(0);  // stopped cleanly: a hung DDS teardown is no failure
    return 0;
  } catch (const config::ConfigError& e) {
    std::cerr << "imp-viewer: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {  // a bad --address or --log-level
    std::cerr << "imp-viewer: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-viewer: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace imp::viewer

int main(int argc, char** argv) { return imp::viewer::run(argc, argv); }
