#include "imp/cli/episode_command.hpp"
#include "imp/common/regular_file_option.hpp"

#include "episode_plot.hpp"
#include "gnuplot.hpp"
#include "imp/common/json_config.hpp"
#include "imp/generator/trajectory_spec.hpp"
#include "imp/physics/episode.hpp"
#include "imp/physics/episode_io.hpp"
#include "imp/physics/scene_file.hpp"

#include <cerrno>
#include <fstream>
#include <iostream>

namespace imp::cli {
namespace {

using physics::Impedance;

// Flags override one field of every joint; their length must match the learner arm.
void apply_flag(const std::vector<double>& values, const char* flag, std::size_t joints,
                Impedance& imp, double physics::JointImpedance::*field) {
  if (values.empty()) return;
  if (values.size() != joints) {
    throw config::ConfigError(std::string("--") + flag + ": expected " + std::to_string(joints) +
                              " comma-separated values (one per learner joint), got " +
                              std::to_string(values.size()));
  }
  for (std::size_t i = 0; i < joints; ++i) {
    if (!(values[i] >= 0.0)) {
      throw config::ConfigError(std::string("--") + flag + ": expected values >= 0, got " +
                                std::to_string(values[i]));
    }
    imp.joints[i].*field = values[i];
  }
}

}  // namespace

CLI::App* add_episode_command(CLI::App& app, EpisodeArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "episode", "Run one episode in-process and print its summary as JSON");
  cmd->add_option("--scene", a.scene_file, "Scene file (JSON); default: the paper's arm")
      ->check(files::kRegularFile);
  cmd->add_option("--trajectory", a.trajectory_file,
                  "Trajectory spec (JSON); default: random interpolated joint targets")
      ->check(files::kRegularFile);
  cmd->add_option("--impedance", a.impedance_file,
                  "Impedance file (JSON: kp, ki, kd, max_impulse arrays); default: the scene's "
                  "gains")
      ->check(files::kRegularFile);
  cmd->add_option("--kp", a.kp, "kp per learner joint, comma-separated")->delimiter(',');
  cmd->add_option("--ki", a.ki, "ki per learner joint, comma-separated")->delimiter(',');
  cmd->add_option("--kd", a.kd, "kd per learner joint, comma-separated")->delimiter(',');
  cmd->add_option("--max-impulse", a.max_impulse,
                  "Motor max impulse (N m s per physics step) per learner joint")
      ->delimiter(',');
  cmd->add_option("--seed", a.seed, "Seed for the trajectory (replaces the spec's seeds)");
  cmd->add_option("--csv", a.csv_file, "Write the per-step record to this CSV file");
  cmd->add_option("--plot", a.plot_file,
                  "Write the joint tracking (target and actual, per joint) and the energies to "
                  "this PNG (gnuplot)");
  return cmd;
}

int run_episode_command(const EpisodeArgs& a) {
  physics::Scene scene;
  gen::TrajectorySpec spec;
  Impedance imp;
  try {
    scene = a.scene_file.empty() ? physics::default_scene() : physics::load_scene(a.scene_file);
    if (!a.trajectory_file.empty()) {
      spec = gen::load_trajectory_spec(a.trajectory_file);
    } else {
      spec.joints.kind = gen::RandomTrajectorySpec{};
    }
    imp = physics::scene_impedance(scene);
    if (!a.impedance_file.empty()) {
      const nlohmann::json doc = config::load_json_file(a.impedance_file);
      imp = physics::parse_impedance(config::Node(doc, a.impedance_file), imp);
    }
    const std::size_t n = imp.joints.size();
    apply_flag(a.kp, "kp", n, imp, &physics::JointImpedance::kp);
    apply_flag(a.ki, "ki", n, imp, &physics::JointImpedance::ki);
    apply_flag(a.kd, "kd", n, imp, &physics::JointImpedance::kd);
    apply_flag(a.max_impulse, "max-impulse", n, imp, &physics::JointImpedance::max_impulse);
  } catch (const config::ConfigError& e) {
    std::cerr << "imp episode: " << e.what() << "\n";
    return 2;
  }

  gen::SampledTrajectory trajectory;
  try {
    trajectory = gen::sample_trajectory(spec, physics::sampling_context(scene, a.seed));
  } catch (const std::invalid_argument& e) {
    std::cerr << "imp episode: the trajectory does not fit the scene: " << e.what() << "\n";
    return 2;
  }

  physics::EpisodeRunner runner(scene);
  physics::EpisodeOptions options;
  options.record = !a.csv_file.empty() || !a.plot_file.empty();
  const physics::EpisodeResult result = runner.run(trajectory, imp, options);

  if (result.summary.status == physics::EpisodeStatus::invalid_input) {
    std::cerr << "imp episode: " << result.summary.reason << "\n";
    return 2;
  }
  if (!a.csv_file.empty()) {
    std::ofstream csv(a.csv_file);
    if (!csv) {
      std::cerr << "imp episode: cannot write " << a.csv_file << "\n";
      return 1;
    }
    physics::write_record_csv(csv, result.record);
  }
  if (!a.plot_file.empty()) {
    std::string script;
    try {
      script = episode_plot_script(result.record, a.plot_file, scene.name);
    } catch (const std::invalid_argument& e) {
      std::cerr << "imp episode: --plot: cannot write a gnuplot script: " << e.what() << "\n";
      return 2;
    }
    const int rc = run_gnuplot(script);
    if (rc == ENOENT) {
      std::cerr << "imp episode: --plot: gnuplot not found (deploy/setup.sh installs "
                   "gnuplot-nox)\n";
      return 1;
    }
    if (rc != 0) {
      std::cerr << "imp episode: --plot: gnuplot failed to write " << a.plot_file << "\n";
      return 1;
    }
  }
  nlohmann::json out = physics::summary_to_json(result.summary);
  out["scene"] = scene.name;
  std::cout << out.dump(2) << "\n";
  return result.summary.status == physics::EpisodeStatus::ok ? 0 : 1;
}

}  // namespace imp::cli
