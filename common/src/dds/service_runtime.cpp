#include <algorithm>
#include "imp/dds/service_runtime.hpp"

#include "imp/common/json_config.hpp"
#include "imp/common/regular_file.hpp"
#include "imp/common/regular_file_option.hpp"
#include "imp/common/version.hpp"
#include "imp/dds/domain.hpp"
#include "imp/dds/log_sink.hpp"
#include "imp/dds/topics.hpp"

#include <imp/msg/livePubSubTypes.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <stdexcept>

namespace imp::dds {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void imp_service_on_stop_signal(int) { g_stop.store(true); }

// Samples dropped by every reader of this process: GuardedPubSub counts per type, so this
// sums the types of idl/imp.idl and idl/live.idl (those a service can read).
std::uint64_t rejected_samples() {
  namespace m = imp::msg;
  return GuardedPubSub<m::ServiceStatusPubSubType>::rejected() +
         GuardedPubSub<m::ScenePubSubType>::rejected() +
         GuardedPubSub<m::PolicyPubSubType>::rejected() +
         GuardedPubSub<m::TrajectoryRequestPubSubType>::rejected() +
         GuardedPubSub<m::TrajectoryPubSubType>::rejected() +
         GuardedPubSub<m::EpisodeRequestPubSubType>::rejected() +
         GuardedPubSub<m::EpisodeResultPubSubType>::rejected() +
         GuardedPubSub<m::LearnerProgressPubSubType>::rejected() +
         GuardedPubSub<m::LogRecordPubSubType>::rejected() +
         GuardedPubSub<m::ArmStatePubSubType>::rejected() +
         GuardedPubSub<m::ImpedanceCommandPubSubType>::rejected() +
         GuardedPubSub<m::SetpointPubSubType>::rejected() +
         GuardedPubSub<m::EStopPubSubType>::rejected() +
         GuardedPubSub<m::ArmStatusPubSubType>::rejected() +
         GuardedPubSub<m::PartnerStatePubSubType>::rejected();
}

// The warning when the count grows: at most one per 10 s, so that a flood of bad samples
// costs one log line per 10 s, not one per sample (the logger would drown in them).
struct RejectedReport {
  std::mutex mutex;
  std::uint64_t reported = 0;
  std::chrono::steady_clock::time_point last{};
};
RejectedReport g_rejected;
constexpr std::chrono::seconds rejected_warn_interval{10};
constexpr std::uintmax_t kMaxConfigFileBytes = 1 << 20;  // a few dozen options need a few KB

}  // namespace

void add_service_options(CLI::App& app, ServiceOptions& o) {
  app.set_config("--config", "",
                 "Read options from this INI/TOML file (keys: long option names; an unknown key "
                 "is an error; a regular file of at most 1 MiB)");
  // A misspelt key that is skipped is a setting the user believes in and does not have: an
  // error, as an unknown flag is.
  app.allow_config_extras(CLI::config_extras_mode::error);
  app.add_option("--dds-profile", o.dds.profile_file,
                 "Fast DDS XML profile (deploy/profiles/); default: loopback only, or "
                 "$IMP_DDS_PROFILE")
      ->check(files::kRegularFile);
  add_domain_option(app, o.dds.domain);  // --domain, else $IMP_DOMAIN, else $ROS_DOMAIN_ID
  add_version_flag(app);
  // Network settings of the DDS layer (participant.hpp; each also an environment variable).
  app.add_option("--dds-interface", o.dds.interface,
                 "The one interface UDP may use: name, address or subnet (default: "
                 "$IMP_DDS_INTERFACE; none: loopback only)");
  app.add_option("--dds-peers", o.dds.peers,
                 "Unicast discovery peers host[:port],... (default: $IMP_DDS_PEERS)");
  app.add_option("--discovery-server", o.dds.discovery_server,
                 "Fast DDS discovery server(s) host:port,... (default: $IMP_DISCOVERY_SERVER)");
  // DDS-Security (imp/dds/security.hpp, docs/security.md).
  app.add_option("--dds-security", o.dds.security,
                 "DDS-Security keystore (deploy/security/make-keystore.sh); default: "
                 "$IMP_DDS_SECURITY; none: security off");
  app.add_option("--dds-identity", o.dds.identity,
                 "Its identity (default: $IMP_DDS_IDENTITY, else the service id)");
  app.add_option("--id", o.id, "Service id (default: <kind>-<host>-<pid>)");
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error or critical")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical"}));
}

void add_version_flag(CLI::App& app) {
  // The program's name is known only once parse() has taken it from argv[0].
  app.set_version_flag("--version", [&app] {
    const std::string path = app.get_name();
    const auto slash = path.find_last_of('/');
    return imp::version_line(slash == std::string::npos ? path : path.substr(slash + 1));
  });
}

std::optional<int> parse_service_command_line(CLI::App& app, int argc, char** argv) {
  // CLI11 reads the --config file before any check of the option runs, with a plain ifstream:
  // a FIFO blocks the open for ever and /dev/zero is read until memory runs out. Checked here,
  // before the parse (a regular file, bounded like every other input).
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    std::string path;
    if (arg == "--config" && i + 1 < argc) {
      path = argv[i + 1];
    } else if (arg.rfind("--config=", 0) == 0) {
      path = arg.substr(9);
    } else {
      continue;
    }
    std::string why = files::regular_file_check(path);  // names the path
    std::error_code ec;
    if (why.empty() && std::filesystem::file_size(path, ec) > kMaxConfigFileBytes) {
      why = path + " is larger than " + std::to_string(kMaxConfigFileBytes) + " bytes";
    }
    if (!why.empty()) {
      const std::string self = argv[0];  // app's name is set only by parse()
      std::cerr << self.substr(self.find_last_of('/') + 1) << ": --config: " << why << "\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return std::nullopt;
}

std::string host_name() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string build_id() { return std::string(imp::version()) + "+" + imp::build_id(); }

ServiceRuntime::ServiceRuntime(std::string kind, const ServiceOptions& options)
    : kind_(std::move(kind)) {
  id_ = options.id.empty() ? kind_ + "-" + host_name() + "-" + std::to_string(::getpid())
                           : options.id;
  if (id_.size() > 128) {  // the contract bounds service ids (idl/imp.idl)
    // A usage error like a bad file (exit 2 in every service's main), not a failure.
    throw config::ConfigError("--id: at most 128 characters, got " + std::to_string(id_.size()));
  }
  DdsConfig dds = options.dds;
  dds.name = id_;
  node_ = std::make_unique<Node>(dds);
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  network_sink_ = std::make_shared<DdsLogSink>(*node_, kind_, id_);
  logger_ = std::make_shared<spdlog::logger>(id_, spdlog::sinks_init_list{console, network_sink_});
  logger_->set_level(spdlog::level::from_str(options.log_level));
  logger_->flush_on(spdlog::level::warn);
  status_ = std::make_unique<Writer<imp::msg::ServiceStatusPubSubType, imp::msg::ServiceStatus>>(
      *node_, topic::service_status, TopicKind::state);
  std::signal(SIGINT, imp_service_on_stop_signal);
  std::signal(SIGTERM, imp_service_on_stop_signal);
  logger_->info("{} {} started on domain {} ({})", kind_, id_, dds.domain,
                node_->network());
}

ServiceRuntime::~ServiceRuntime() {
  publish_status("stopping");
  logger_->info("{} stopped", id_);
  // Let the last status and log records reach their readers before the node goes.
  status_->wait_acknowledged(std::chrono::milliseconds(500));
  // Up to 2 s for the log: a logger busy with a flood of imp/log (tests/integration/scripts/
  // log_flood.sh) acknowledged a learner's last 2 records too late for 500 ms, and they were
  // lost with the process (a loss at a sender's end that no seq gap shows). Only a reader
  // that is behind makes a service wait.
  network_sink_->wait_acknowledged(std::chrono::milliseconds(2000));
  logger_.reset();
}

bool ServiceRuntime::stopping() const { return g_stop.load(); }
const std::atomic<bool>* ServiceRuntime::stop_flag() const { return &g_stop; }

void ServiceRuntime::publish_status(const std::string& state, std::uint32_t slots,
                                    std::uint32_t in_flight, std::uint64_t completed,
                                    const std::vector<std::string>& request_writers) {
  imp::msg::ServiceStatus s;
  s.service_id(id_);
  s.kind(kind_);
  s.host(host_name());
  s.pid(static_cast<std::uint32_t>(::getpid()));
  s.state(state);
  s.slots(slots);
  s.in_flight(in_flight);
  s.completed(completed);
  s.build_id(build_id());
  s.time_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                std::chrono::system_clock::now().time_since_epoch())
                .count());
  // The contract holds 1024 (a learner past them is not confirmed and waits), of 32 hex digits.
  auto& listed = s.request_writers();
  listed.reserve(std::min<std::size_t>(request_writers.size(), 1024));
  for (const auto& w : request_writers) {
    if (listed.size() == 1024) break;
    if (w.size() <= 32) listed.emplace_back(w);
  }
  const std::uint64_t rejected = rejected_samples();
  s.rejected(rejected);
  status_->write(s);
  std::lock_guard<std::mutex> lock(g_rejected.mutex);
  const auto now = std::chrono::steady_clock::now();
  if (rejected > g_rejected.reported &&
      (g_rejected.reported == 0 || now - g_rejected.last >= rejected_warn_interval)) {
    logger_->warn("dropped {} sample(s) since start that broke the contract's size bounds or "
                  "could not be decoded ({} new; the senders are not named: docs/security.md)",
                  rejected, rejected - g_rejected.reported);
    g_rejected.reported = rejected;
    g_rejected.last = now;
  }
}

}  // namespace imp::dds
