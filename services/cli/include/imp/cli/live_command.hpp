#pragma once
// `imp live`: watch an arm's live state stream (imp/arm/state and imp/arm/status, idl/live.idl)
// from imp-arm-bridge or imp-physics --role live; both look the same here. With --activate it
// is also a minimal operator (commands at 50 Hz), with --estop/--release an e-stop button.

#include "imp/cli/observe_commands.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace imp::cli {

struct LiveArgs {
  ObserveDdsArgs dds;
  std::string arm;            ///< only this arm (empty: every arm)
  std::uint64_t count = 0;    ///< stop after this many printed state lines (0: until stopped)
  std::uint64_t every = 10;   ///< print a line per this many received samples (--rate)
  double duration_s = 0;      ///< 0: until SIGINT/SIGTERM or --count
  bool no_status = false;     ///< do not print status changes
  bool utc = false;
  // Operator mode (commander id "imp-live", which the arm's allowed_commanders must list):
  bool activate = false;      ///< activate the arm and command it while watching; deactivate at the end
  double kp = 2.0, kd = 0.05, torque_limit = 0.5;  ///< N m/rad, N m s/rad, N m (every joint)
  std::vector<double> target; ///< rad per joint (empty: hold where it is)
  bool estop = false;         ///< engage the e-stop of --arm (or "*") and exit
  bool release = false;       ///< release it and exit
  std::string reason = "imp live";
};

CLI::App* add_live_command(CLI::App& app, LiveArgs& args);
/// Exit codes: 0 stopped (count, duration or signal), 1 DDS failure.
int run_live_command(const LiveArgs& args);

}  // namespace imp::cli
