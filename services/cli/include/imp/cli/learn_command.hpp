#pragma once
// `imp learn`: learning run in-process (learner and physics in one process, no DDS), and
// `imp plot`: PNGs of a run with gnuplot.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace imp::cli {

struct LearnArgs {
  std::string experiment_file;
  std::string resume_dir;
  std::string out_dir;
  std::optional<std::size_t> budget;
  std::optional<std::uint64_t> seed;
  std::string algorithm;
  double progress_interval = 2.0;
  double checkpoint_interval = 1.0;
  bool quiet = false;
};

CLI::App* add_learn_command(CLI::App& app, LearnArgs& args);
/// 0 completed (or interrupted cleanly: checkpoint written), 1 runtime failure, 2 bad input.
int run_learn_command(const LearnArgs& args);

struct PlotArgs {
  std::string run_dir;
  /// The learning curve draws every k-th evaluation, k the smallest that keeps it at or
  /// below this many (gnuplot holds every point it draws: 3 million evaluations took 52 s
  /// and 580 MB to plot).
  std::uint64_t max_points = 200000;
};

CLI::App* add_plot_command(CLI::App& app, PlotArgs& args);
int run_plot_command(const PlotArgs& args);

}  // namespace imp::cli
