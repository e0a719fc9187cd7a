// `imp tail` (live imp/log) and `imp log-read` (a recording): log records as
// "HH:MM:SS.mmm LEVEL service_id@host: message". The logic is imp::logger's; this is glue.
#include "imp/cli/observe_commands.hpp"
#include "imp/common/regular_file_option.hpp"

#include "imp/dds/endpoints.hpp"
#include "imp/dds/participant.hpp"
#include "imp/dds/topics.hpp"
#include "imp/logger/log_format.hpp"
#include "imp/logger/msg_json.hpp"
#include "imp/logger/mcap_recording.hpp"
#include "imp/logger/recording.hpp"
#include "imp/common/printable.hpp"
#include "imp/common/teardown_watchdog.hpp"

#include <imp/msg/impPubSubTypes.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <exception>
#include <fstream>
#include <iostream>
#include <limits>

namespace imp::cli {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
extern "C" void on_tail_signal(int) { g_stop.store(true); }

const std::vector<std::string> kLevels = {"trace",   "debug", "info",    "warn",
                                          "warning", "error", "critical"};

void add_filter_options(CLI::App* cmd, LogFilterArgs& f) {
  cmd->add_option("--service", f.service, "Only records of this service kind (e.g. physics)");
  cmd->add_option("--level", f.level, "Only records at this level or above")
      ->check(CLI::IsMember(kLevels));
  cmd->add_option("--host", f.host, "Only records from this host");
  cmd->add_option("--id", f.id, "Only records of this service id");
  cmd->add_flag("--utc", f.utc, "Print times in UTC (default: local time)");
}

logger::LogFilter to_filter(const LogFilterArgs& f) {
  logger::LogFilter filter;
  filter.service = f.service;
  filter.host = f.host;
  filter.service_id = f.id;
  filter.min_level = f.level;
  filter.validate();
  return filter;
}

bool any_filter(const LogFilterArgs& f) {
  return !f.service.empty() || !f.level.empty() || !f.host.empty() || !f.id.empty();
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Restores the previous SIGINT/SIGTERM handlers when it goes out of scope.
class StopOnSignal {
 public:
  StopOnSignal() {
    g_stop.store(false);
    old_int_ = std::signal(SIGINT, on_tail_signal);
    old_term_ = std::signal(SIGTERM, on_tail_signal);
  }
  ~StopOnSignal() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }

 private:
  void (*old_int_)(int) = SIG_DFL;
  void (*old_term_)(int) = SIG_DFL;
};

}  // namespace

void add_observe_dds_options(CLI::App& cmd, ObserveDdsArgs& a) {
  cmd.add_option("--domain", a.domain, "DDS domain id")->check(CLI::Range(0, 232));
  cmd.add_option("--dds-profile", a.profile_file,
                 "Fast DDS XML profile (deploy/profiles/); default: loopback only, or "
                 "$IMP_DDS_PROFILE")
      ->check(files::kRegularFile);
}

CLI::App* add_tail_command(CLI::App& app, TailArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "tail", "Follow the log records of every service (imp/log), with the recent history");
  add_filter_options(cmd, a.filter);
  cmd->add_flag("--since-start", a.since_start,
                "Only records sent after tail started (skip the history writers keep)");
  cmd->add_option("--duration", a.duration_s, "Stop after this many seconds (default: on Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  add_observe_dds_options(*cmd, a.dds);
  return cmd;
}

int run_tail_command(const TailArgs& a) {
  logger::LogFilter filter;
  try {
    filter = to_filter(a.filter);
  } catch (const std::exception& e) {
    std::cerr << "imp tail: " << e.what() << '\n';
    return 2;
  }
  const auto tz = a.filter.utc ? logger::TimeZone::utc : logger::TimeZone::local;
  StopOnSignal signals;
  const std::int64_t start_ns = now_ns();
  const auto start = Clock::now();
  const auto end = a.duration_s > 0 ? start + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(a.duration_s))
                                    : Clock::time_point::max();
  // The history arrives in bursts, one per writer, as they are discovered: the records of
  // the first half second are sorted by time before they are printed.
  const auto history_until = start + 500ms;
  try {
    dds::DdsConfig config{a.dds.domain, a.dds.profile_file,
                          "imp-tail-" + std::to_string(::getpid())};
    dds::Node node(config);
    dds::Reader<imp::msg::LogRecordPubSubType, imp::msg::LogRecord> reader(node, dds::topic::log,
                                                                           dds::TopicKind::log);
    std::vector<logger::LogEntry> pending;
    bool history = true;
    while (!g_stop.load() && Clock::now() < end) {
      for (const auto& r : reader.wait_take(100ms)) {
        logger::LogEntry e = logger::to_log_entry(r);
        if (a.since_start && e.time_ns < start_ns) continue;
        if (filter.matches(e)) pending.push_back(std::move(e));
      }
      if (history && Clock::now() < history_until && Clock::now() < end) continue;
      if (history) {
        std::stable_sort(pending.begin(), pending.end(),
                         [](const auto& x, const auto& y) { return x.time_ns < y.time_ns; });
        history = false;
      }
      for (const auto& e : pending) std::cout << text::printable(logger::format_log_line(e, tz)) << '\n';
      std::cout.flush();
      pending.clear();
    }
    for (const auto& e : pending) std::cout << text::printable(logger::format_log_line(e, tz)) << '\n';
    std::cout.flush();
    imp::set_teardown_exit_status(0);  // every line is out: a hung DDS teardown is no failure
  } catch (const std::exception& e) {
    std::cerr << "imp tail: " << e.what() << '\n';
    return 1;
  }
  return 0;
}

CLI::App* add_log_read_command(CLI::App& app, LogReadArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "log-read",
      "Print a recording of imp-logger: log records as log lines, other samples as "
      "'<time> <topic> <json>'");
  cmd->add_option("FILE", a.file, "A recording (.mcap, or the older .jsonl) of imp-logger")
      ->required()
      ->check(files::kRegularFile);
  cmd->add_option("--topic", a.topics,
                  "Only samples of this topic (repeatable; default: all, "
                  "or imp/log when a log filter is given)");
  add_filter_options(cmd, a.filter);
  cmd->add_flag("--set", a.whole_set,
                "Read every rotated part of FILE's recording (.N ... .1, then the active file)");
  return cmd;
}

/// Prints every record of `reader` (a RecordingReader or McapRecordingReader) as log-read
/// does; the reader's warnings go to stderr as they come.
template <class Reader>
void print_recording(Reader& reader, const std::vector<std::string>& topics,
                     const logger::LogFilter& filter, logger::TimeZone tz) {
  std::size_t warned = 0;
  auto warn = [&] {
    for (; warned < reader.warnings().size(); ++warned) {
      std::cout.flush();
      std::cerr << "imp log-read: warning: " << text::printable(reader.warnings()[warned]) << '\n';
    }
  };
  logger::Record r;
  while (reader.next(r)) {
    warn();
    if (!topics.empty() && std::find(topics.begin(), topics.end(), r.topic) == topics.end()) {
      continue;
    }
    if (r.topic == dds::topic::log) {
      try {
        const logger::LogEntry e = logger::log_entry_from_json(r.sample);
        // The message is outside input: escaped, so that it cannot move the cursor or fake
        // a line.
        if (filter.matches(e)) std::cout << text::printable(logger::format_log_line(e, tz)) << '\n';
        continue;
      } catch (const std::invalid_argument&) {
        // Not a well-formed log record: printed like any other sample below.
      }
    }
    // JSON escapes every C0 control character itself; ensure_ascii escapes the rest (C1
    // controls, bidirectional overrides) as \uXXXX.
    std::cout << logger::format_clock(r.t, tz) << ' ' << text::printable(r.topic) << ' '
              << r.sample.dump(-1, ' ', true, nlohmann::json::error_handler_t::replace) << '\n';
  }
  warn();
  std::cout.flush();
}

int run_log_read_command(const LogReadArgs& a) {
  logger::LogFilter filter;
  try {
    filter = to_filter(a.filter);
  } catch (const std::exception& e) {
    std::cerr << "imp log-read: " << e.what() << '\n';
    return 2;
  }
  if (!std::ifstream(a.file)) {
    std::cerr << "imp log-read: " << a.file << ": cannot open it\n";
    return 1;
  }
  std::vector<std::string> topics = a.topics;
  if (topics.empty() && any_filter(a.filter)) topics.push_back(dds::topic::log);
  const auto tz = a.filter.utc ? logger::TimeZone::utc : logger::TimeZone::local;

  // MCAP (imp-logger's default) or the older JSON lines, told apart by the file's magic.
  if (logger::is_mcap_file(a.file)) {
    logger::McapRecordingReader reader(a.whole_set ? logger::mcap_recording_set(a.file)
                                                   : std::vector<std::string>{a.file});
    print_recording(reader, topics, filter, tz);
  } else {
    logger::RecordingReader reader(a.whole_set ? logger::recording_set(a.file)
                                               : std::vector<std::string>{a.file});
    print_recording(reader, topics, filter, tz);
  }
  return 0;
}

}  // namespace imp::cli
