#pragma once
// Watching a running stack: `imp tail` (the live imp/log of every service), `imp ps` (services
// and learners from imp/service/status and imp/learner/progress) and `imp log-read` (a
// recording of imp-logger). docs/logger.md. tail and ps join the DDS domain through
// imp::dds::Node (loopback only unless a profile says otherwise); log-read needs no DDS.

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace imp::cli {

/// The DDS options of the observing commands (the services' --domain and --dds-profile).
struct ObserveDdsArgs {
  int domain = 0;
  std::string profile_file;  ///< empty: loopback only, or $IMP_DDS_PROFILE
  // The DDS layer's network settings (imp/dds/participant.hpp); empty: their variables.
  std::string interface;
  std::string peers;
  std::string discovery_server;
};

/// Adds --domain and --dds-profile to `cmd`.
void add_observe_dds_options(CLI::App& cmd, ObserveDdsArgs& args);

/// Which log records to show (LogFilter's fields) and how to print their times.
struct LogFilterArgs {
  std::string service;  ///< kind
  std::string level;    ///< minimum level
  std::string host;
  std::string id;
  bool utc = false;
};

struct TailArgs {
  ObserveDdsArgs dds;
  LogFilterArgs filter;
  bool since_start = false;  ///< only records sent after tail started (skip the kept history)
  double duration_s = 0;     ///< 0: until SIGINT/SIGTERM
};

/// Adds the subcommand and its options to `app`; `args` receives the values.
CLI::App* add_tail_command(CLI::App& app, TailArgs& args);
/// Exit codes: 0 stopped (signal or --duration), 1 DDS failure, 2 bad input.
int run_tail_command(const TailArgs& args);

struct PsArgs {
  ObserveDdsArgs dds;
  double wait_s = 10;   ///< upper bound on waiting for discovery to complete
  double quiet_s = 1;   ///< complete after this long without a discovery event or new sender
  bool all = false;     ///< also services that stopped or went silent (> 2 s)
  bool json = false;    ///< one JSON object instead of the tables
};

CLI::App* add_ps_command(CLI::App& app, PsArgs& args);
/// Exit codes: 0 ok, 1 no services found (stderr says "no services") or a DDS failure,
/// 2 bad input.
int run_ps_command(const PsArgs& args);

struct LogReadArgs {
  std::string file;
  std::vector<std::string> topics;  ///< empty: every topic
  LogFilterArgs filter;             ///< applies to imp/log records
  bool whole_set = false;           ///< read every rotated part of FILE's recording, oldest first
};

CLI::App* add_log_read_command(CLI::App& app, LogReadArgs& args);
/// Exit codes: 0 ok (skipped lines are warned about on stderr), 1 the file cannot be read,
/// 2 bad input.
int run_log_read_command(const LogReadArgs& args);

}  // namespace imp::cli
