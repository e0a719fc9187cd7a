// `imp replay`: MCAP recording -> the bus. Each message's CDR is decoded with its topic's type
// support (a message that does not decode is skipped with a warning) and written by a writer
// of that topic's QoS, at log_time offsets divided by --speed. Glue: the reading is
// imp::logger's McapReader, the writers imp::dds's.
#include "imp/cli/replay_command.hpp"
#include "imp/common/regular_file_option.hpp"

#include "imp/common/printable.hpp"
#include "imp/common/teardown_watchdog.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/participant.hpp"
#include "imp/logger/mcap_reader.hpp"
#include "imp/logger/mcap_recording.hpp"
#include "imp/logger/topic_types.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

namespace imp::cli {
namespace {

using namespace std::chrono_literals;
namespace lg = imp::logger;

std::atomic<bool> g_replay_stop{false};
extern "C" void on_replay_signal(int) { g_replay_stop.store(true); }

dds::TopicKind kind_of(lg::TopicQos q) {
  switch (q) {
    case lg::TopicQos::state: return dds::TopicKind::state;
    case lg::TopicQos::stream: return dds::TopicKind::stream;
    case lg::TopicQos::log: return dds::TopicKind::log;
    case lg::TopicQos::sample: return dds::TopicKind::sample;
    case lg::TopicQos::command: return dds::TopicKind::command;
  }
  return dds::TopicKind::state;
}

class TopicWriterBase {
 public:
  virtual ~TopicWriterBase() = default;
  /// False when the bytes are not a sample of the topic's type (or the write failed).
  virtual bool publish(const std::vector<std::uint8_t>& cdr) = 0;
  virtual void wait_acknowledged(std::chrono::milliseconds timeout) = 0;
};

template <class PubSub, class Data>
class TopicWriter final : public TopicWriterBase {
 public:
  TopicWriter(dds::Node& node, const lg::TopicInfo& info)
      // Lossless: the services' stream writers keep the last 64 samples per instance, which a
      // replay at speed outruns (a second logger recorded 125 of 128 replayed results).
      : writer_(node, info.topic, dds::lossless_writer_qos(kind_of(info.qos))) {}
  bool publish(const std::vector<std::uint8_t>& cdr) override {
    if (cdr.size() < 4 || cdr.size() > lg::max_cdr_sample_bytes) return false;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(cdr.size()));
    std::copy(cdr.begin(), cdr.end(), payload.data);
    payload.length = static_cast<std::uint32_t>(cdr.size());
    Data sample;
    try {
      if (!type_.deserialize(&payload, &sample)) return false;
    } catch (...) {
      return false;
    }
    return writer_.write(sample);
  }
  void wait_acknowledged(std::chrono::milliseconds timeout) override {
    writer_.wait_acknowledged(timeout);
  }

 private:
  PubSub type_;
  dds::Writer<PubSub, Data> writer_;
};

/// Makes the writer of `topic` on first use; null for a topic that is not imp's.
class Writers {
 public:
  explicit Writers(dds::Node& node) : node_(node) {}
  TopicWriterBase* get(const std::string& topic) {
    const auto it = writers_.find(topic);
    if (it != writers_.end()) return it->second.get();
    std::unique_ptr<TopicWriterBase> w;
    lg::for_each_topic([&](const lg::TopicInfo& info, auto tag) {
      using Tag = decltype(tag);
      if (topic == info.topic)
        w = std::make_unique<TopicWriter<typename Tag::pubsub, typename Tag::data>>(node_, info);
    });
    return writers_.emplace(topic, std::move(w)).first->second.get();
  }
  void wait_acknowledged(std::chrono::milliseconds timeout) {
    for (auto& [topic, w] : writers_)
      if (w) w->wait_acknowledged(timeout);
  }
  /// Creates every writer up front, so that readers match them during the discovery wait.
  void create_all(const std::vector<std::string>& only) {
    lg::for_each_topic([&](const lg::TopicInfo& info, auto) {
      if (only.empty() || std::find(only.begin(), only.end(), info.topic) != only.end())
        get(info.topic);
    });
  }

 private:
  dds::Node& node_;
  std::map<std::string, std::unique_ptr<TopicWriterBase>> writers_;
};

}  // namespace

CLI::App* add_replay_command(CLI::App& app, ReplayArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "replay", "Republish an MCAP recording of imp-logger on the bus, at the recorded pace "
                "or scaled by --speed");
  cmd->add_option("FILE", a.file, "A recording (.mcap) of imp-logger")
      ->required()
      ->check(files::kRegularFile);
  cmd->add_flag("--set", a.whole_set,
                "Replay every rotated part of FILE's recording (.N ... .1, then the active file)");
  cmd->add_option("--topic", a.topics, "Only this topic (repeatable; default: every topic)");
  cmd->add_option("--speed", a.speed, "Pace: 1 as recorded, 2 twice as fast, 0 as fast as possible")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--discovery-wait", a.discovery_s,
                  "Seconds to wait for readers before the first message")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 60.0));
  add_observe_dds_options(*cmd, a.dds);
  return cmd;
}

int run_replay_command(const ReplayArgs& a) {
  if (!lg::is_mcap_file(a.file)) {
    std::cerr << "imp replay: " << text::printable(a.file)
              << ": not an MCAP recording (imp replay reads the .mcap files of imp-logger)\n";
    return 1;
  }
  const std::vector<std::string> files =
      a.whole_set ? lg::mcap_recording_set(a.file) : std::vector<std::string>{a.file};
  g_replay_stop.store(false);
  auto old_int = std::signal(SIGINT, on_replay_signal);
  auto old_term = std::signal(SIGTERM, on_replay_signal);
  std::uint64_t sent = 0, skipped = 0;
  int rc = 0;
  bool summarised = false;
  auto summarise = [&] {
    std::cerr << "imp replay: sent " << sent << " messages" << (skipped ? ", skipped " : "")
              << (skipped ? std::to_string(skipped) : std::string()) << '\n';
    summarised = true;
  };
  try {
    dds::DdsConfig config{a.dds.domain, a.dds.profile_file,
                          "imp-replay-" + std::to_string(::getpid())};
    dds::Node node(config);
    Writers writers(node);
    writers.create_all(a.topics);
    std::this_thread::sleep_for(std::chrono::duration<double>(a.discovery_s));

    bool first = true;
    std::uint64_t t0 = 0;
    const auto start = std::chrono::steady_clock::now();
    for (const auto& file : files) {
      std::unique_ptr<lg::McapReader> reader;
      try {
        reader = std::make_unique<lg::McapReader>(file);
      } catch (const std::exception& e) {
        std::cerr << "imp replay: warning: " << text::printable(e.what()) << '\n';
        continue;
      }
      lg::McapMessage m;
      std::size_t warned = 0;
      while (!g_replay_stop.load() && reader->next(m)) {
        for (; warned < reader->warnings().size(); ++warned)
          std::cerr << "imp replay: warning: " << text::printable(reader->warnings()[warned]) << '\n';
        if (!a.topics.empty() && std::find(a.topics.begin(), a.topics.end(), m.topic) == a.topics.end())
          continue;
        if (first) {
          t0 = m.log_time;
          first = false;
        }
        if (a.speed > 0 && m.log_time > t0) {
          const auto due = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                       std::chrono::duration<double, std::nano>(
                                           static_cast<double>(m.log_time - t0) / a.speed));
          while (!g_replay_stop.load() && std::chrono::steady_clock::now() < due)
            std::this_thread::sleep_until(std::min(due, std::chrono::steady_clock::now() + 100ms));
        }
        TopicWriterBase* w = writers.get(m.topic);
        if (!w || m.message_encoding != "cdr" || !w->publish(m.data)) {
          if (skipped++ < 10)
            std::cerr << "imp replay: warning: " << text::printable(file) << ": message "
                      << m.sequence << " on " << text::printable(m.topic)
                      << ": not a sample of an imp topic: skipped\n";
          continue;
        }
        ++sent;
      }
      for (; warned < reader->warnings().size(); ++warned)
        std::cerr << "imp replay: warning: " << text::printable(reader->warnings()[warned]) << '\n';
    }
    writers.wait_acknowledged(2000ms);
    // Said before the participant is torn down, which may hang (teardown_watchdog.hpp): the
    // replay is complete, and a hung teardown must not change its verdict.
    summarise();
    imp::set_teardown_exit_status(0);
  } catch (const std::exception& e) {
    std::cerr << "imp replay: " << text::printable(e.what()) << '\n';
    rc = 1;
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  if (!summarised) summarise();
  return rc;
}

}  // namespace imp::cli
