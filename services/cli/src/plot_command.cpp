#include "imp/cli/learn_command.hpp"

#include "imp/learner/experiment.hpp"
#include "imp/physics/episode_io.hpp"

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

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

bool run_gnuplot(const std::string& script_path, const std::string& script) {
  std::ofstream(script_path) << script;
  const std::string cmd = "gnuplot '" + script_path + "'";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace

CLI::App* add_plot_command(CLI::App& app, PlotArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "plot", "Write PNGs of a run (learning curve; the best policy's tracking and energies)");
  cmd->add_option("run_dir", a.run_dir, "Run directory written by imp learn")
      ->required()
      ->check(CLI::ExistingDirectory);
  return cmd;
}

int run_plot_command(const PlotArgs& a) {
  const std::string dir = a.run_dir;
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    std::cerr << "imp plot: gnuplot not found (deploy/setup.sh installs gnuplot-nox)\n";
    return 1;
  }
  learn::ExperimentSpec spec;
  nlohmann::json best;
  try {
    spec = learn::load_experiment(dir + "/experiment.json");
    best = config::load_json_file(dir + "/best.json");
  } catch (const config::ConfigError& e) {
    std::cerr << "imp plot: " << e.what() << "\n";
    return 2;
  }

  // The best policy's episode, recorded (the run itself records summaries only).
  learn::ExperimentSetup setup(spec);
  const auto weights = best.at("weights").get<std::vector<double>>();
  const learn::PolicyEvaluation eval = setup.evaluate(weights, true);
  const std::string episode_csv = dir + "/best_episode.csv";
  {
    std::ofstream out(episode_csv);
    physics::write_record_csv(out, eval.episode.record);
  }

  const std::string header = first_line(episode_csv);
  const physics::ArmSpec& arm = setup.scene().learner();
  const std::string objective = learn::to_string(spec.objective.kind);
  bool ok = true;

  std::ostringstream curve;
  curve << "set terminal pngcairo size 900,500 noenhanced\n"
        << "set output '" << dir << "/learning_curve.png'\n"
        << "set datafile separator ','\n"
        << "set title '" << spec.name << " (" << spec.algorithm << "): " << objective << "'\n"
        << "set xlabel 'evaluation'\nset ylabel '" << objective << "'\nset grid\n"
        << "set key outside right top\n"
        << "plot '" << dir << "/evaluations.csv' using 1:3 skip 1 with points pt 7 ps 0.4 "
        << "lc rgb '#9999cc' title 'evaluated', '' using 1:12 skip 1 with lines lw 2 "
        << "lc rgb '#cc3333' title 'best so far'\n";
  ok = run_gnuplot(dir + "/learning_curve.gp", curve.str()) && ok;

  std::ostringstream tracking;
  tracking << "set terminal pngcairo noenhanced size 900," << 250 * arm.joints.size() << "\n"
           << "set output '" << dir << "/best_tracking.png'\n"
           << "set datafile separator ','\nset grid\nset xlabel 'time (s)'\n"
           << "set multiplot layout " << arm.joints.size() << ",1 title 'best policy: "
           << "joint targets and angles'\n";
  for (const auto& joint : arm.joints) {
    const std::string name = arm.name + "." + joint.name;
    tracking << "set ylabel '" << joint.name << " (rad)'\n"
             << "plot '" << episode_csv << "' using 1:" << column_of(header, "q_target." + name)
             << " skip 1 with lines lw 2 title 'target', '' using 1:"
             << column_of(header, "q." + name) << " skip 1 with lines lw 1 title 'actual'\n";
  }
  tracking << "unset multiplot\n";
  ok = run_gnuplot(dir + "/best_tracking.gp", tracking.str()) && ok;

  std::ostringstream energy;
  energy << "set terminal pngcairo size 900,500 noenhanced\n"
         << "set output '" << dir << "/best_energy.png'\n"
         << "set datafile separator ','\nset grid\n"
         << "set title 'best policy: elastic energy over the episode'\n"
         << "set xlabel 'time (s)'\nset ylabel 'energy (J)'\n"
         << "plot '" << episode_csv << "' using 1:" << column_of(header, "spring_energy")
         << " skip 1 with lines title 'interaction spring', '' using 1:"
         << column_of(header, "joint_spring_energy")
         << " skip 1 with lines title 'joint virtual springs (0.5 kp e^2)'\n";
  ok = run_gnuplot(dir + "/best_energy.gp", energy.str()) && ok;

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
