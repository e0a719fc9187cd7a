// imp-logger: records every imp/ topic (idl/imp.idl and idl/live.idl) to MCAP, or to the older
// JSON lines (docs/logger.md), and announces itself on imp/service/status. Thin glue: options,
// one DDS reader per topic of imp::logger::for_each_topic, and the recorders of imp::logger.
#include "imp/common/json_config.hpp"
#include "imp/common/teardown_watchdog.hpp"
#include "imp/common/version.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/service_runtime.hpp"
#include "imp/dds/topics.hpp"
#include "imp/logger/log_gaps.hpp"
#include "imp/logger/sample_losses.hpp"
#include "imp/logger/mcap_recording.hpp"
#include "imp/logger/recording.hpp"
#include "imp/logger/topic_types.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <exception>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace {

using namespace std::chrono_literals;
namespace idds = imp::dds;
namespace lg = imp::logger;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

idds::TopicKind kind_of(lg::TopicQos q) {
  switch (q) {
    case lg::TopicQos::state: return idds::TopicKind::state;
    case lg::TopicQos::stream: return idds::TopicKind::stream;
    case lg::TopicQos::log: return idds::TopicKind::log;
    case lg::TopicQos::sample: return idds::TopicKind::sample;
    case lg::TopicQos::command: return idds::TopicKind::command;
  }
  return idds::TopicKind::state;
}

/// Where records go: the MCAP recorder or the JSON lines writer (exactly one of them).
struct Sink {
  std::unique_ptr<lg::McapRecorder> mcap;
  std::unique_ptr<lg::RecordingWriter> jsonl;
  std::vector<std::uint64_t> counts;  ///< per topic, for_each_topic's order
  lg::LogGapTracker gaps;             ///< imp/log records lost per sender (gaps in its seq)

  std::uint64_t records() const { return mcap ? mcap->records() : jsonl->records(); }
  std::uint64_t rotations() const { return mcap ? mcap->rotations() : jsonl->rotations(); }
  const std::string& path() const { return mcap ? mcap->path() : jsonl->path(); }
  void tick() {
    if (mcap) mcap->tick();
    else jsonl->flush();
  }
  void finish() {
    if (mcap) mcap->finish();
    else jsonl->flush();
  }
};

class ChannelBase {
 public:
  virtual ~ChannelBase() = default;
  /// Records what arrived (waiting up to `wait` for a first sample); returns how many.
  virtual std::size_t drain(Sink& out, std::chrono::milliseconds wait) = 0;
  virtual std::vector<std::string> matched_writers() const = 0;
  virtual const std::string& topic() const = 0;
  /// Samples the middleware reported lost on this topic (never to arrive).
  virtual std::uint64_t lost() const = 0;
};

template <class PubSub, class Data>
class Channel final : public ChannelBase {
 public:
  Channel(idds::Node& node, const lg::TopicInfo& info, std::size_t index)
      : name_(info.topic), index_(index), reader_(node, info.topic, kind_of(info.qos)) {}
  std::size_t drain(Sink& out, std::chrono::milliseconds wait) override {
    const auto samples = wait.count() > 0 ? reader_.wait_take(wait) : reader_.take();
    const std::int64_t t = now_ns();  // receive time: when this thread took them
    for (const auto& s : samples) {
      if (out.mcap) {
        out.mcap->write(index_, t, lg::encode_cdr(s, type_));
      } else {
        out.jsonl->write({t, name_, lg::to_json(s)});
      }
    }
    out.counts[index_] += samples.size();
    if constexpr (std::is_same_v<Data, imp::msg::LogRecord>) {
      for (const auto& s : samples) out.gaps.observe(s.service_id().to_string(), s.seq());
    }
    return samples.size();
  }
  std::vector<std::string> matched_writers() const override { return reader_.matched_writers(); }
  const std::string& topic() const override { return name_; }
  std::uint64_t lost() const override { return reader_.lost(); }

 private:
  std::string name_;
  std::size_t index_;
  PubSub type_;
  idds::Reader<PubSub, Data> reader_;
};

struct Channels {
  explicit Channels(idds::Node& node) {
    lg::for_each_topic([&](const lg::TopicInfo& info, auto tag) {
      using Tag = decltype(tag);
      all.push_back(std::make_unique<Channel<typename Tag::pubsub, typename Tag::data>>(
          node, info, all.size()));
      if (all.back()->topic() == idds::topic::episode_request) requests = all.back().get();
    });
  }
  /// Waits up to `timeout` for a log record (the busiest topic), then drains every topic.
  std::size_t drain(Sink& out, std::chrono::milliseconds timeout) {
    std::size_t n = all.front()->drain(out, timeout);  // imp/log is first
    for (auto& c : all) n += c->drain(out, 0ms);
    return n;
  }
  lg::TopicLosses losses() const {
    lg::TopicLosses out;
    for (const auto& c : all) out.emplace_back(c->topic(), c->lost());
    return out;
  }
  std::vector<std::unique_ptr<ChannelBase>> all;
  ChannelBase* requests = nullptr;
};

std::string per_topic(const Sink& sink, const Channels& channels) {
  std::string s;
  for (std::size_t i = 0; i < channels.all.size(); ++i) {
    if (!s.empty()) s += ", ";
    s += channels.all[i]->topic() + " " + std::to_string(sink.counts[i]);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"imp-logger: records every imp/ topic to MCAP (or JSON lines) (docs/logger.md)"};
  idds::ServiceOptions service;
  lg::McapRecordingOptions rec;
  std::string format = "mcap";
  std::uint64_t chunk_bytes = rec.chunk.max_chunk_bytes;
  idds::add_service_options(app, service);
  app.add_option("--format", format, "Recording format: mcap, or jsonl (the older JSON lines)")
      ->capture_default_str()
      ->check(CLI::IsMember({"mcap", "jsonl"}));
  app.add_option("--dir", rec.dir, "Directory of the recordings")->capture_default_str();
  app.add_option("--max-bytes", rec.max_bytes, "Rotate a file before it exceeds this size")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-seconds", rec.max_seconds,
                 "Rotate a file this many seconds old (0: by size only; mcap only)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e9));
  app.add_option("--keep", rec.keep, "Files of one recording to keep, the active one included")
      ->capture_default_str()
      ->check(CLI::Range(1u, 100000u));
  app.add_option("--chunk-ms", rec.chunk_ms,
                 "Close an MCAP chunk this old: at most this much is lost to a kill -9")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3600000.0));
  app.add_option("--chunk-bytes", chunk_bytes, "Close an MCAP chunk at this much data")
      ->capture_default_str()
      ->check(CLI::Range(static_cast<std::uint64_t>(1024), static_cast<std::uint64_t>(1) << 30));
  app.add_option("--zstd-level", rec.chunk.zstd_level, "zstd level of MCAP chunks (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 19));
  if (auto code = imp::dds::parse_service_command_line(app, argc, argv)) return *code;
  rec.chunk.max_chunk_bytes = chunk_bytes;
  rec.library = std::string("imp-logger ") + imp::build_id();

  Sink sink;
  try {
    if (format == "mcap") {
      sink.mcap = std::make_unique<lg::McapRecorder>(rec);
    } else {
      sink.jsonl = std::make_unique<lg::RecordingWriter>(
          lg::RecordingOptions{rec.dir, rec.max_bytes, rec.keep});
    }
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
    sink.counts.assign(channels.all.size(), 0);
    log.info("recording every imp/ topic ({} topics) as {} to {} (rotate at {} bytes, keep {})",
             channels.all.size(), format, sink.path(), rec.max_bytes, rec.keep);
    runtime->publish_status("idle", 0, 0, 0);
    auto next_status = std::chrono::steady_clock::now() + 500ms;
    std::vector<std::string> announced;
    std::uint64_t rotations = 0;
    lg::LossWarnings loss_warnings;  // at most one line per 10 s
    lg::SampleLosses sample_losses;  // likewise
    while (!runtime->stopping()) {
      channels.drain(sink, 50ms);
      sink.tick();
      if (auto lost = loss_warnings.poll(sink.gaps, std::chrono::steady_clock::now())) {
        log.warn("{}", *lost);
      }
      if (auto lost = sample_losses.poll(channels.losses(), std::chrono::steady_clock::now())) {
        log.warn("{}", *lost);
      }
      if (sink.rotations() != rotations) {
        rotations = sink.rotations();
        log.info("rotated the recording ({} rotations, {} records)", rotations, sink.records());
      }
      // The request writers it has matched: learners wait for this (bounded) before their
      // first request, so that a recording holds a run from its start. Sent at once when
      // it changes.
      auto matched = channels.requests->matched_writers();
      if (std::chrono::steady_clock::now() >= next_status || matched != announced) {
        runtime->publish_status("idle", 0, 0, sink.records(), matched);
        announced = std::move(matched);
        next_status += 500ms;
        if (next_status < std::chrono::steady_clock::now())
          next_status = std::chrono::steady_clock::now() + 500ms;
      }
    }
    log.info("stopping: recorded {} records to {}; {}; {}", sink.records(), sink.path(),
             sink.gaps.summary(), lg::SampleLosses::summary(channels.losses()));
    runtime->publish_status("stopping", 0, 0, sink.records());
    channels.drain(sink, 200ms);  // what arrived meanwhile, our own last records included
    sink.finish();
    // On stderr only (after the last record): what a reader of the file can check it against.
    std::cerr << "imp-logger: recorded " << sink.records() << " records per topic: "
              << per_topic(sink, channels) << '\n'
              << "imp-logger: " << lg::SampleLosses::summary(channels.losses()) << '\n'
              << "imp-logger: " << sink.gaps.summary() << '\n';
  } catch (const std::exception& e) {
    log.error("recording failed: {}", e.what());
    rc = 1;
  }
  sink.mcap.reset();
  sink.jsonl.reset();
  // The recording is closed: a hung DDS teardown (teardown_watchdog.hpp) must not change the
  // verdict on it.
  imp::set_teardown_exit_status(rc);
  runtime.reset();
  return rc;
}
