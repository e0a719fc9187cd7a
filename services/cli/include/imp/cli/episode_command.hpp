#pragma once
// `imp episode`: one episode in-process from a scene file, a trajectory spec and impedance
// parameters; prints the summary as JSON.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace imp::cli {

struct EpisodeArgs {
  std::string scene_file;       ///< empty: the paper's arm
  std::string trajectory_file;  ///< empty: random interpolated joints, no partner signal
  std::string impedance_file;   ///< empty: the scene's gains
  std::vector<double> kp, ki, kd, max_impulse;  ///< per learner joint; override the file
  std::optional<std::uint64_t> seed;
  std::string csv_file;
  std::string plot_file;  ///< PNG of the joint tracking and the energies (gnuplot)
};

/// Adds the subcommand and its options to `app`; `args` receives the values.
CLI::App* add_episode_command(CLI::App& app, EpisodeArgs& args);

/// Runs it. Exit codes: 0 ok, 1 the episode diverged (summary still printed), 2 bad input.
int run_episode_command(const EpisodeArgs& args);

}  // namespace imp::cli
