#pragma once
// `imp replay FILE`: republishes an MCAP recording of imp-logger on the bus, each message on
// its topic with its topic's QoS, at the recorded pace or scaled (docs/logger.md).

#include "imp/cli/observe_commands.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace imp::cli {

struct ReplayArgs {
  ObserveDdsArgs dds;
  std::string file;
  bool whole_set = false;           ///< every rotated part of FILE's recording, oldest first
  std::vector<std::string> topics;  ///< empty: every topic
  double speed = 1;                 ///< 2: twice as fast; 0: as fast as possible
  double discovery_s = 1;           ///< wait this long for readers before the first message
};

CLI::App* add_replay_command(CLI::App& app, ReplayArgs& args);
/// Exit codes: 0 done (or stopped by SIGINT/SIGTERM), 1 the file cannot be read or a DDS
/// failure, 2 bad input.
int run_replay_command(const ReplayArgs& args);

}  // namespace imp::cli
