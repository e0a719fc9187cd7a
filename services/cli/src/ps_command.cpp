// `imp ps`: the services (imp/service/status) and learners (imp/learner/progress) that are
// present, as two tables or JSON. It waits until discovery of what is present is complete
// (imp::logger::DiscoveryWait decides; this file only feeds it the participant's discovery
// events and the samples), bounded by --wait. The tables are imp::logger's; this is glue.
#include "imp/cli/observe_commands.hpp"

#include "imp/common/json_config.hpp"
#include "imp/common/teardown_watchdog.hpp"
#include "imp/dds/endpoints.hpp"
#include "imp/dds/participant.hpp"
#include "imp/dds/topics.hpp"
#include "imp/logger/status_table.hpp"

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <imp/msg/impPubSubTypes.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>

namespace imp::cli {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace rtps = eprosima::fastrtps::rtps;

template <class T>
std::string text_of(const T& value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

// Moves Fast DDS's discovery callbacks (receive threads) into the DiscoveryWait, under a lock.
class DiscoveryFeed : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  DiscoveryFeed(logger::DiscoveryWait& wait, Clock::time_point start)
      : wait_(wait), start_(start), trace_(std::getenv("IMP_PS_TRACE") != nullptr) {}
  void trace(const std::string& what) {
    if (trace_) std::cerr << "imp ps: " << now() << " s: " << what << '\n';
  }

  /// Our own participant (ignored) and partition (status writers of other partitions, i.e.
  /// other domains under one discovery server, are not ours to list).
  void set_own(const rtps::GuidPrefix_t& own, const std::string& partition) {
    std::lock_guard<std::mutex> lock(mutex_);
    own_ = text_of(own);
    partition_ = partition;
  }

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    const std::string key = text_of(info.info.m_guid.guidPrefix);
    const std::string name = info.info.m_participantName.to_string();
    std::lock_guard<std::mutex> lock(mutex_);
    if (key == own_ || ignored_.count(key) > 0) return;
    // Other observing tools (imp ps, imp tail) have no status to list: waiting for their
    // endpoints would only make several ps started at once wait for each other.
    // A Fast DDS discovery server has no endpoints of its own either: its GUID prefix is
    // "DS" + id + "_EPROSIMA" (44.53.<id>.5f.45.50.52.4f.53.49.4d.41).
    const bool server = key.rfind("44.53.", 0) == 0 &&
                        key.size() > 26 && key.compare(key.size() - 26, 26,
                                                       "5f.45.50.52.4f.53.49.4d.41") == 0;
    if (server || name.rfind("imp-ps-", 0) == 0 || name.rfind("imp-tail-", 0) == 0) {
      ignored_.insert(key);
      return;
    }
    switch (info.status) {
      case rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
        trace("participant " + key + " (" + logger::printable(name) + ")");
        wait_.participant_found(key, now());
        break;
      case rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
      case rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
        wait_.participant_lost(key, now());
        break;
      default:
        break;
    }
  }

  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                               rtps::ReaderDiscoveryInfo&& info) override {
    endpoint(info.info.guid(), false, info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER);
  }

  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              rtps::WriterDiscoveryInfo&& info) override {
    bool status_writer = info.info.topicName().to_string() == dds::topic::service_status;
    if (status_writer) {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto names = info.info.m_qos.m_partition.names();
      const bool ours = partition_.empty()
                            ? names.empty()
                            : std::find(names.begin(), names.end(), partition_) != names.end();
      status_writer = ours;
    }
    endpoint(info.info.guid(), status_writer,
             info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER);
  }

  double now() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  std::mutex& mutex() { return mutex_; }

 private:
  void endpoint(const rtps::GUID_t& guid, bool status_writer, bool removed) {
    const std::string participant = text_of(guid.guidPrefix);
    std::lock_guard<std::mutex> lock(mutex_);
    if (participant == own_ || ignored_.count(participant) > 0) return;
    trace(std::string(removed ? "lost " : "") + (status_writer ? "status writer " : "endpoint ") +
          text_of(guid));
    if (removed) {
      wait_.endpoint_lost(participant, text_of(guid), now());
    } else {
      wait_.endpoint_found(participant, text_of(guid), status_writer, now());
    }
  }

  logger::DiscoveryWait& wait_;
  Clock::time_point start_;
  bool trace_;
  std::mutex mutex_;
  std::set<std::string> ignored_;  ///< participants of other observing tools
  std::string own_ = "(not yet known)";
  std::string partition_;
};

}  // namespace

CLI::App* add_ps_command(CLI::App& app, PsArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "ps",
      "List the running services and learners (from their status and progress topics), once "
      "discovery of every present participant is complete. Exit 1 when none is found");
  cmd->add_option("--wait", a.wait_s,
                  "Upper bound in seconds on waiting for discovery to complete")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--quiet-period", a.quiet_s,
                  "Discovery counts as complete when nothing new was discovered or heard for "
                  "this many seconds (and every status writer found was heard from)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--all", a.all,
                "Also services that are stopping or whose last status is older than 2 s");
  cmd->add_flag("--json", a.json, "One JSON object on stdout instead of the tables");
  add_observe_dds_options(*cmd, a.dds);
  cmd->add_option("--dds-interface", a.dds.interface,
                  "The one interface UDP may use: name, address or subnet (default: "
                  "$IMP_DDS_INTERFACE)");
  cmd->add_option("--dds-peers", a.dds.peers, "Discovery peers host[:port],... ($IMP_DDS_PEERS)");
  cmd->add_option("--discovery-server", a.dds.discovery_server,
                  "Discovery server(s) host:port,... ($IMP_DISCOVERY_SERVER)");
  return cmd;
}

/// Prints what discovery found (tables or --json) and returns the exit status.
static int report(const logger::StatusBoard& board, logger::DiscoveryWait::State state,
                  const std::string& pending, const PsArgs& a) {
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  const auto services = board.services(now, a.all);
  const auto learners = board.learners();
  const bool complete = state == logger::DiscoveryWait::State::complete;
  if (!pending.empty()) {
    std::cerr << "imp ps: discovery incomplete after --wait " << a.wait_s << " s (" << pending
              << "): the list may miss services\n";
  }
  if (a.json) {
    std::cout << logger::format_ps_json(services, learners, now, complete);
  } else if (!services.empty()) {
    std::cout << logger::format_services_table(services, now) << '\n'
              << logger::format_learners_table(learners);
  }
  std::cout.flush();
  if (services.empty()) {
    std::cerr << "imp ps: no services on domain " << a.dds.domain << '\n';
    return 1;
  }
  return 0;
}

int run_ps_command(const PsArgs& a) {
  logger::StatusBoard board;
  const auto start = Clock::now();
  logger::DiscoveryWait wait(a.quiet_s, a.wait_s);
  DiscoveryFeed feed(wait, start);
  logger::DiscoveryWait::State state = logger::DiscoveryWait::State::waiting;
  std::string pending;
  try {
    dds::DdsConfig config{a.dds.domain, a.dds.profile_file, "imp-ps-" + std::to_string(::getpid())};
    config.listener = &feed;
    config.interface = a.dds.interface;
    config.peers = a.dds.peers;
    config.discovery_server = a.dds.discovery_server;
    config.observer = true;  // sees every endpoint under a discovery server
    // No type objects are generated (idl/CMakeLists.txt): the TypeObjectFactory race that
    // killed imp ps in 2 of 60 runs cannot happen.
    dds::Node node(config);
    feed.set_own(node.participant()->guid().guidPrefix, node.partition());
    dds::Reader<imp::msg::ServiceStatusPubSubType, imp::msg::ServiceStatus> status(
        node, dds::topic::service_status, dds::TopicKind::state);
    dds::Reader<imp::msg::LearnerProgressPubSubType, imp::msg::LearnerProgress> progress(
        node, dds::topic::learner_progress, dds::TopicKind::log);
    while (state == logger::DiscoveryWait::State::waiting) {
      const auto samples = status.wait_take(20ms);
      for (const auto& p : progress.take()) board.add(p);
      std::lock_guard<std::mutex> lock(feed.mutex());
      for (const auto& s : samples) {
        feed.trace("status of " + logger::printable(s.service_id().to_string()));
        board.add(s);
        wait.status_heard(s.service_id().to_string() + "\n" + s.host().to_string() + "\n" + std::to_string(s.pid()),
                          feed.now());
      }
      state = wait.state(feed.now());
      if (state == logger::DiscoveryWait::State::timed_out) pending = wait.pending();
    }
    // Reported while the participant still exists: its teardown may hang
    // (teardown_watchdog.hpp), and the answer must be out before it.
    const int code = report(board, state, pending, a);
    imp::set_teardown_exit_status(code);
    return code;
  } catch (const config::ConfigError& e) {  // a bad profile or network setting
    std::cerr << "imp ps: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp ps: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace imp::cli
