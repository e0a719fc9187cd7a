// imp-logger: records every imp/ topic to JSON lines (docs/logger.md) and announces itself on
// imp/service/status. Thin glue: options, the DDS readers, and imp::logger::RecordingWriter.
#include "imp/dds/endpoints.hpp"
#include "imp/common/json_config.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/logger/msg_json.hpp"
#include "imp/logger/recording.hpp"

#include <imp/msg/impPubSubTypes.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <exception>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

namespace {

using namespace std::chrono_literals;
namespace idds = imp::dds;
namespace msg = imp::msg;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// One subscription: a reader and the topic name it records under.
template <class PubSub, class Data>
struct Channel {
  Channel(idds::Node& node, const char* topic_name, idds::TopicKind kind)
      : name(topic_name), reader(node, topic_name, kind) {}
  /// Appends what arrived since the last call; returns how many.
  std::size_t drain(imp::logger::RecordingWriter& out) {
    const auto samples = reader.take();
    const std::int64_t t = now_ns();  // receive time: when this thread took them
    for (const auto& s : samples) out.write({t, name, imp::logger::to_json(s)});
    return samples.size();
  }
  std::string name;
  idds::Reader<PubSub, Data> reader;
};

struct Channels {
  explicit Channels(idds::Node& n)
      : log(n, idds::topic::log, idds::TopicKind::log),
        status(n, idds::topic::service_status, idds::TopicKind::state),
        scene(n, idds::topic::scene, idds::TopicKind::state),
        policy(n, idds::topic::policy, idds::TopicKind::state),
        trajectory_request(n, idds::topic::trajectory_request, idds::TopicKind::state),
        trajectory(n, idds::topic::trajectory, idds::TopicKind::state),
        episode_request(n, idds::topic::episode_request, idds::TopicKind::stream),
        episode_result(n, idds::topic::episode_result, idds::TopicKind::stream),
        progress(n, idds::topic::learner_progress, idds::TopicKind::log) {}

  /// Waits up to `timeout` for a log record (the busiest topic), then drains every topic.
  std::size_t drain(imp::logger::RecordingWriter& out, std::chrono::milliseconds timeout) {
    const auto first = log.reader.wait_take(timeout);
    const std::int64_t t = now_ns();
    for (const auto& s : first) out.write({t, log.name, imp::logger::to_json(s)});
    return first.size() + log.drain(out) + status.drain(out) + scene.drain(out) + policy.drain(out) +
           trajectory_request.drain(out) + trajectory.drain(out) + episode_request.drain(out) +
           episode_result.drain(out) + progress.drain(out);
  }

  Channel<msg::LogRecordPubSubType, msg::LogRecord> log;
  Channel<msg::ServiceStatusPubSubType, msg::ServiceStatus> status;
  Channel<msg::ScenePubSubType, msg::Scene> scene;
  Channel<msg::PolicyPubSubType, msg::Policy> policy;
  Channel<msg::TrajectoryRequestPubSubType, msg::TrajectoryRequest> trajectory_request;
  Channel<msg::TrajectoryPubSubType, msg::Trajectory> trajectory;
  Channel<msg::EpisodeRequestPubSubType, msg::EpisodeRequest> episode_request;
  Channel<msg::EpisodeResultPubSubType, msg::EpisodeResult> episode_result;
  Channel<msg::LearnerProgressPubSubType, msg::LearnerProgress> progress;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"imp-logger: records every imp/ topic to JSON lines (docs/logger.md)"};
  idds::ServiceOptions service;
  imp::logger::RecordingOptions rec;
  idds::add_service_options(app, service);
  app.add_option("--dir", rec.dir, "Directory of the recordings")->capture_default_str();
  app.add_option("--max-bytes", rec.max_bytes, "Rotate a file before it exceeds this size")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--keep", rec.keep, "Files of one recording to keep, the active one included")
      ->capture_default_str()
      ->check(CLI::Range(1u, 100000u));
  if (auto code = imp::dds::parse_service_command_line(app, argc, argv)) return *code;

  std::unique_ptr<imp::logger::RecordingWriter> writer;
  try {
    writer = std::make_unique<imp::logger::RecordingWriter>(rec);
  } catch (const std::exception& e) {
    std::cerr << "imp-logger: " << e.what() << '\n';
    return 2;
  }

  std::unique_ptr<idds::ServiceRuntime> runtime;
  try {
    runtime = std::make_unique<idds::ServiceRuntime>("logger", service);
  } catch (const imp::config::ConfigError& e) {  // a bad --dds-profile
    std::cerr << "imp-logger: " << e.what() << '\n';
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "imp-logger: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp-logger: " << e.what() << '\n';
    return 1;
  }
  auto& log = runtime->log();
  int rc = 0;
  try {
    Channels channels(runtime->node());
    log.info("recording every imp/ topic to {} (rotate at {} bytes, keep {})", writer->path(),
             rec.max_bytes, rec.keep);
    runtime->publish_status("idle", 0, 0, 0);
    auto next_status = std::chrono::steady_clock::now() + 500ms;
    std::vector<std::string> announced;
    std::uint64_t rotations = 0;
    while (!runtime->stopping()) {
      channels.drain(*writer, 50ms);
      writer->flush();
      if (writer->rotations() != rotations) {
        rotations = writer->rotations();
        log.info("rotated the recording ({} rotations, {} records)", rotations, writer->records());
      }
      // The request writers it has matched: learners wait for this (bounded) before their
      // first request, so that a recording holds a run from its start. Sent at once when
      // it changes.
      auto matched = channels.episode_request.reader.matched_writers();
      if (std::chrono::steady_clock::now() >= next_status || matched != announced) {
        runtime->publish_status("idle", 0, 0, writer->records(), matched);
        announced = std::move(matched);
        next_status += 500ms;
        if (next_status < std::chrono::steady_clock::now())
          next_status = std::chrono::steady_clock::now() + 500ms;
      }
    }
    log.info("stopping: recorded {} records to {}", writer->records(), writer->path());
    runtime->publish_status("stopping", 0, 0, writer->records());
    channels.drain(*writer, 200ms);  // what arrived meanwhile, our own last records included
    writer->flush();
  } catch (const std::exception& e) {
    log.error("recording failed: {}", e.what());
    rc = 1;
  }
  writer.reset();
  runtime.reset();
  return rc;
}
