// imp-generator: samples the trajectories learners ask for (imp/trajectory/request, with the
// scene on imp/scene) and publishes them on imp/trajectory (transient-local), so every worker
// runs the very same samples. DDS glue only; the sampling is the generator library's.
#include "imp/common/hash.hpp"
#include "imp/common/json_config.hpp"
#include "imp/common/teardown_watchdog.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/generator/trajectory_message.hpp"
#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/scene_file.hpp"

#include <CLI/CLI.hpp>
#include <imp/msg/impPubSubTypes.h>

#include <chrono>
#include <iostream>
#include <map>
#include <set>

using namespace imp;

namespace {

// Samples one request; the message carries an error instead when the inputs are bad.
msg::Trajectory sample(const msg::TrajectoryRequest& req, const std::string& scene_json) {
  msg::Trajectory out;
  out.trajectory_id(req.trajectory_id());
  if (content_hash(req.scene_hash().to_string() + "\n" + req.spec_json()) != req.trajectory_id().to_string()) {
    out.error("trajectory id does not match the hash of its scene and spec");
    return out;
  }
  try {
    const std::string origin = "trajectory request " + req.trajectory_id().to_string();
    const nlohmann::json scene_doc = config::parse_json_text(scene_json, "scene " + req.scene_hash().to_string());
    const physics::Scene scene = physics::parse_scene(config::Node(scene_doc, "scene"));
    const nlohmann::json spec_doc = config::parse_json_text(req.spec_json(), origin);
    const gen::TrajectorySpec spec = gen::parse_trajectory_spec(config::Node(spec_doc, origin));
    return gen::to_message(req.trajectory_id().to_string(),
                           gen::sample_trajectory(spec, physics::sampling_context(scene)));
  } catch (const std::exception& e) {
    out.error(std::string(e.what()).substr(0, 4096));  // the contract's bound
    return out;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"imp-generator: samples trajectories for learners and publishes them"};
  imp::dds::ServiceOptions options;
  imp::dds::add_service_options(app, options);
  if (auto code = imp::dds::parse_service_command_line(app, argc, argv)) return *code;
  try {
    imp::dds::ServiceRuntime rt("generator", options);
    imp::dds::Reader<msg::ScenePubSubType, msg::Scene> scenes(rt.node(), imp::dds::topic::scene,
                                                       imp::dds::TopicKind::state);
    imp::dds::Reader<msg::TrajectoryRequestPubSubType, msg::TrajectoryRequest> requests(
        rt.node(), imp::dds::topic::trajectory_request, imp::dds::TopicKind::state);
    imp::dds::Writer<msg::TrajectoryPubSubType, msg::Trajectory> out(rt.node(), imp::dds::topic::trajectory,
                                                                imp::dds::TopicKind::state);
    std::map<std::string, std::string> scene_json;
    std::map<std::string, msg::TrajectoryRequest> pending;
    std::set<std::string> published;
    std::uint64_t count = 0;
    auto last_status = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    while (!rt.stopping()) {
      for (auto& s : scenes.take()) scene_json[s.scene_hash().to_string()] = s.json();
      for (auto& r : requests.wait_take(std::chrono::milliseconds(50))) {
        if (!published.count(r.trajectory_id().to_string())) pending[r.trajectory_id().to_string()] = r;
      }
      for (auto it = pending.begin(); it != pending.end();) {
        auto scene = scene_json.find(it->second.scene_hash().to_string());
        if (scene == scene_json.end()) {
          ++it;
          continue;
        }
        const msg::Trajectory t = sample(it->second, scene->second);
        if (t.error().empty()) {
          rt.log().info("published trajectory {} ({} steps, {} joints)", t.trajectory_id(),
                        t.steps(), t.joints());
        } else {
          rt.log().error("trajectory {}: {}", t.trajectory_id(), t.error());
        }
        out.write(t);
        published.insert(it->first);
        ++count;
        it = pending.erase(it);
      }
      if (std::chrono::steady_clock::now() - last_status >= std::chrono::milliseconds(500)) {
        rt.publish_status(pending.empty() ? "idle" : "busy", 0,
                          static_cast<std::uint32_t>(pending.size()), count);
        last_status = std::chrono::steady_clock::now();
      }
    }
    imp::set_teardown_exit_status(0);  // stopped cleanly: a hung DDS teardown is no failure
    return 0;
  } catch (const imp::config::ConfigError& e) {
    std::cerr << "imp-generator: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-generator: " << e.what() << "\n";
    return 1;
  }
}
