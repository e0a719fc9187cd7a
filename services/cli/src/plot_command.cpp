#include "imp/cli/learn_command.hpp"

#include "gnuplot.hpp"
#include "imp/learner/experiment.hpp"
#include "imp/physics/episode_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <memory>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace imp::cli {
namespace {

// 1-based gnuplot column of `name` in a CSV header, 0 if absent.
int column_of(const std::string& header, const std::string& name) {
  std::stringstream s(header);
  std::string field;
  for (int i = 1; std::getline(s, field, ','); ++i) {
    if (field == name) return i;
  }
  return 0;
}

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

std::string gp(const std::string& text) { return gnuplot_literal(text); }

// Data rows of a CSV (lines after the header), read in blocks: the file may be gigabytes.
std::uint64_t data_rows(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> block(1 << 20);
  std::uint64_t lines = 0;
  bool ends_with_newline = true;
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const std::streamsize n = in.gcount();
    if (n <= 0) break;
    lines += static_cast<std::uint64_t>(std::count(block.data(), block.data() + n, '\n'));
    ends_with_newline = block[static_cast<std::size_t>(n - 1)] == '\n';
  }
  if (!ends_with_newline) ++lines;  // a last row without its newline (a run killed mid-write)
  return lines > 0 ? lines - 1 : 0;
}

std::string ordinal(std::uint64_t n) {
  const std::uint64_t tens = n % 100;
  const char* suffix = tens >= 11 && tens <= 13 ? "th"
                       : n % 10 == 1            ? "st"
                       : n % 10 == 2            ? "nd"
                       : n % 10 == 3            ? "rd"
                                                : "th";
  return std::to_string(n) + suffix;
}

}  // namespace

CLI::App* add_plot_command(CLI::App& app, PlotArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "plot", "Write PNGs of a run (learning curve; the best policy's tracking and energies)");
  cmd->add_option("run_dir", a.run_dir, "Run directory written by imp learn")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--max-points", a.max_points,
                  "The learning curve draws every k-th evaluation, k the smallest that keeps "
                  "it at or below this many")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{10}, std::uint64_t{100000000}));
  return cmd;
}

int run_plot_command(const PlotArgs& a) {
  const std::string dir = a.run_dir;
  learn::ExperimentSpec spec;
  nlohmann::json best;
  std::unique_ptr<learn::ExperimentSetup> setup_ptr;
  std::vector<double> weights;
  try {
    spec = learn::load_experiment(dir + "/experiment.json");
    best = config::load_json_file(dir + "/best.json");
    setup_ptr = std::make_unique<learn::ExperimentSetup>(spec);
    // best.json is outside input: one weight per policy weight, inside the bound.
    const config::Node b(best, dir + "/best.json");
    weights = b.at("weights").as_numbers(setup_ptr->policy().weight_count());
    for (std::size_t i = 0; i < weights.size(); ++i) {
      if (std::fabs(weights[i]) > spec.policy.weight_bound) {
        b.at("weights")[i].fail("a weight in [-weight_bound, weight_bound]");
      }
    }
  } catch (const config::ConfigError& e) {
    std::cerr << "imp plot: " << e.what() << "\n";
    return 2;
  }

  // The best policy's episode, recorded (the run itself records summaries only).
  learn::ExperimentSetup& setup = *setup_ptr;
  const learn::PolicyEvaluation eval = setup.evaluate(weights, true);
  const std::string episode_csv = dir + "/best_episode.csv";
  {
    std::ofstream out(episode_csv);
    physics::write_record_csv(out, eval.episode.record);
  }

  const std::string header = first_line(episode_csv);
  const physics::ArmSpec& arm = setup.scene().learner();
  const std::string objective = learn::to_string(spec.objective.kind);
  std::string curve_script, tracking_script, energy_script;
  const std::string evaluations_csv = dir + "/evaluations.csv";
  const std::uint64_t rows = data_rows(evaluations_csv);
  const std::uint64_t stride = rows > a.max_points ? (rows + a.max_points - 1) / a.max_points : 1;
  const std::string every = stride > 1 ? " every " + std::to_string(stride) : "";
  std::string drawn;
  if (stride > 1) {
    drawn = " (every " + ordinal(stride) + " of " + std::to_string(rows) + " drawn)";
    std::cerr << "imp plot: " << rows << " evaluations: the learning curve draws every "
              << ordinal(stride) << " (--max-points " << a.max_points << ")\n";
  }
  try {
    std::ostringstream curve;
    curve << "set terminal pngcairo size 900,500 noenhanced\n"
          << "set output " << gp(dir + "/learning_curve.png") << "\n"
          << "set datafile separator ','\n"
          << "set title " << gp(spec.name + " (" + spec.algorithm + "): " + objective) << "\n"
          << "set xlabel " << gp("evaluation" + drawn) << "\nset ylabel " << gp(objective)
          << "\nset grid\n"
          << "set key outside right top\n"
          << "plot " << gp(evaluations_csv);
    // Column 13 says whether the optimizer used the value: discarded speculations (DHC with
    // several candidates in flight) are drawn apart, pale, so none looks above the best.
    if (column_of(first_line(evaluations_csv), "committed") == 13) {
      curve << every << " using 1:($13 == 1 ? $3 : 1/0) skip 1 with points pt 7 ps 0.4 "
            << "lc rgb '#5555aa' title 'committed', ''" << every
            << " using 1:($13 == 0 ? $3 : 1/0) skip 1 "
            << "with points pt 6 ps 0.4 lc rgb '#cccccc' title 'discarded speculation', ''";
    } else {  // a run written before the column existed
      curve << every
            << " using 1:3 skip 1 with points pt 7 ps 0.4 lc rgb '#9999cc' title 'evaluated', ''";
    }
    curve << every << " using 1:12 skip 1 with lines lw 2 lc rgb '#cc3333' title 'best so far'\n";
    curve_script = curve.str();

    std::ostringstream tracking;
    tracking << "set terminal pngcairo noenhanced size 900," << 250 * arm.joints.size() << "\n"
             << "set output " << gp(dir + "/best_tracking.png") << "\n"
             << "set datafile separator ','\nset grid\nset xlabel 'time (s)'\n"
             << "set multiplot layout " << arm.joints.size() << ",1 title 'best policy: "
             << "joint targets and angles'\n";
    for (const auto& joint : arm.joints) {
      const std::string name = arm.name + "." + joint.name;
      tracking << "set ylabel " << gp(joint.name + " (rad)") << "\n"
               << "plot " << gp(episode_csv) << " using 1:"
               << column_of(header, "q_target." + name + "_rad")
               << " skip 1 with lines lw 2 title 'target', '' using 1:"
               << column_of(header, "q." + name + "_rad") << " skip 1 with lines lw 1 title 'actual'\n";
    }
    tracking << "unset multiplot\n";
    tracking_script = tracking.str();

    std::ostringstream energy;
    energy << "set terminal pngcairo size 900,500 noenhanced\n"
           << "set output " << gp(dir + "/best_energy.png") << "\n"
           << "set datafile separator ','\nset grid\n"
           << "set title 'best policy: elastic energy over the episode'\n"
           << "set xlabel 'time (s)'\nset ylabel 'energy (J)'\n"
           << "plot " << gp(episode_csv) << " using 1:" << column_of(header, "spring_energy_J")
           << " skip 1 with lines title 'interaction spring', '' using 1:"
           << column_of(header, "joint_spring_energy_J")
           << " skip 1 with lines title 'joint virtual springs (0.5 kp e^2)'\n";
    energy_script = energy.str();
  } catch (const std::invalid_argument& e) {
    std::cerr << "imp plot: cannot write a gnuplot script: " << e.what() << "\n";
    return 2;
  }

  bool ok = true;
  for (const auto& [gp_file, script] :
       {std::pair{dir + "/learning_curve.gp", curve_script},
        std::pair{dir + "/best_tracking.gp", tracking_script},
        std::pair{dir + "/best_energy.gp", energy_script}}) {
    const int rc = run_gnuplot(script, gp_file);
    if (rc == ENOENT) {
      std::cerr << "imp plot: gnuplot not found (deploy/setup.sh installs gnuplot-nox)\n";
      return 1;
    }
    ok = rc == 0 && ok;
  }

  if (!ok) {
    std::cerr << "imp plot: gnuplot failed (scripts are in " << dir << ")\n";
    return 1;
  }
  std::cout << dir << "/learning_curve.png\n"
            << dir << "/best_tracking.png\n"
            << dir << "/best_energy.png\n";
  return 0;
}

}  // namespace imp::cli
