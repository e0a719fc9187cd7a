#pragma once
// What every service executable shares: the conventional options (DESIGN.md: --config,
// --dds-profile, --domain, --id, --log-level), its DDS node, a logger that writes to stderr
// and to imp/log, its status on imp/service/status, and SIGINT/SIGTERM handling.

#include "imp/dds/endpoints.hpp"
#include "imp/dds/participant.hpp"

#include <CLI/CLI.hpp>
#include <imp/msg/impPubSubTypes.h>
#include <spdlog/logger.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace imp::dds {

class DdsLogSink;

struct ServiceOptions {
  DdsConfig dds;
  std::string id;  ///< empty: "<kind>-<host>-<pid>"
  std::string log_level = "info";
};

/// Adds --dds-profile, --domain (imp/dds/domain.hpp: else $IMP_DOMAIN, else $ROS_DOMAIN_ID),
/// --id, --log-level, --version and --config (an INI/TOML file whose keys are the long option
/// names; a key that names no option is an error) to `app`. Sets the app's final callback
/// (add_domain_option).
void add_service_options(CLI::App& app, ServiceOptions& options);

/// Adds --version to `app`: "<program> <version> (build <git describe>)", exit 0.
void add_version_flag(CLI::App& app);

/// Parses the command line; on --help or bad usage returns the exit code to leave with
/// (0 or 2, CLI11 having printed the help or the error), otherwise nothing. A --config that is
/// not a regular file of at most 1 MiB is bad usage, refused before CLI11 opens it.
std::optional<int> parse_service_command_line(CLI::App& app, int argc, char** argv);

std::string host_name();


/// The build identity published in every status ("0.1.0+f057f67-dirty", imp/common/version.hpp):
/// workers built from the same commit give bit-identical results. "-dirty" says the tree had
/// uncommitted changes, which the id cannot tell apart.
std::string build_id();

class ServiceRuntime {
 public:
  /// Throws std::runtime_error (bad profile, DDS failure) and std::invalid_argument (bad
  /// --log-level).
  ServiceRuntime(std::string kind, const ServiceOptions& options);
  ~ServiceRuntime();

  const std::string& kind() const { return kind_; }
  const std::string& id() const { return id_; }
  Node& node() { return *node_; }
  spdlog::logger& log() { return *logger_; }
  /// True once SIGINT or SIGTERM arrived.
  bool stopping() const;
  /// The flag behind stopping(), for loops that take an atomic (learn::LearnOptions::stop).
  const std::atomic<bool>* stop_flag() const;

  /// `request_writers`: the imp/episode/request writers this service's reader matched (the
  /// handshake, see idl/imp.idl); empty for services that read no requests.
  void publish_status(const std::string& state, std::uint32_t slots = 0,
                      std::uint32_t in_flight = 0, std::uint64_t completed = 0,
                      const std::vector<std::string>& request_writers = {});

 private:
  std::string kind_;
  std::string id_;
  std::unique_ptr<Node> node_;
  std::shared_ptr<spdlog::logger> logger_;
  std::shared_ptr<DdsLogSink> network_sink_;
  std::unique_ptr<Writer<imp::msg::ServiceStatusPubSubType, imp::msg::ServiceStatus>> status_;
};

}  // namespace imp::dds
