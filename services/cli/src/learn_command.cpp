#include "imp/cli/learn_command.hpp"

#include "imp/common/regular_file_option.hpp"

#include "imp/common/input_limits.hpp"
#include "imp/common/regular_file.hpp"
#include "imp/learner/evaluator.hpp"
#include "imp/learner/experiment.hpp"
#include "imp/learner/learning_run.hpp"
#include "imp/learner/run_files.hpp"

#include <atomic>
#include <csignal>
#include <fstream>
#include <iostream>

namespace imp::cli {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int) { g_stop.store(true); }

bool file_exists(const std::string& path) { return files::not_regular_reason(path) != "missing"; }

// --budget and --seed are held to the same ranges as the file's keys.
void apply_overrides(const LearnArgs& a, learn::ExperimentSpec& spec) {
  if (a.budget) {
    if (*a.budget < 1 || *a.budget > static_cast<std::size_t>(limits::kMaxBudget)) {
      throw config::ConfigError("--budget: expected an integer in [1, " +
                                std::to_string(limits::kMaxBudget) + "], got " +
                                std::to_string(*a.budget));
    }
    spec.budget = *a.budget;
  }
  if (a.seed) {
    if (*a.seed > static_cast<std::uint64_t>(limits::kMaxSeed)) {
      throw config::ConfigError("--seed: expected an integer in [0, " +
                                std::to_string(limits::kMaxSeed) + "], got " +
                                std::to_string(*a.seed));
    }
    spec.seed = *a.seed;
  }
}

}  // namespace

CLI::App* add_learn_command(CLI::App& app, LearnArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "learn",
      "Learn an impedance policy in-process (no DDS); results go to runs/<experiment>-<time>/");
  cmd->add_option("experiment", a.experiment_file, "Experiment file (JSON)")
      ->check(files::kRegularFile);
  cmd->add_option("--resume", a.resume_dir,
                  "Continue the run in this directory from its checkpoint")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a.out_dir, "Parent directory of the run (default: the experiment's "
                                      "output_dir, usually runs/)");
  cmd->add_option("--budget", a.budget, "Episodes to evaluate (overrides the experiment)");
  cmd->add_option("--seed", a.seed, "Optimizer seed (overrides the experiment)");
  cmd->add_option("--algorithm", a.algorithm,
                  "Optimizer (overrides the experiment's; its parameters are dropped)")
      ->check(CLI::IsMember({"dhc", "bobyqa", "crs2_lm", "cmaes"}));
  cmd->add_option("--progress-interval", a.progress_interval,
                  "Seconds between progress lines on stderr")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--checkpoint-interval", a.checkpoint_interval,
                  "Seconds between checkpoints (one is always written at the end)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--quiet", a.quiet, "No progress lines");
  return cmd;
}

int run_learn_command(const LearnArgs& a) {
  if (a.experiment_file.empty() == a.resume_dir.empty()) {
    std::cerr << "imp learn: give either an experiment file or --resume RUN_DIR\n";
    return 2;
  }
  learn::ExperimentSpec spec;
  std::string run_dir;
  try {
    if (!a.resume_dir.empty()) {
      run_dir = a.resume_dir;
      spec = learn::load_experiment(run_dir + "/experiment.json");
      if (a.budget || a.seed || !a.algorithm.empty()) {
        std::cerr << "imp learn: --budget, --seed and --algorithm cannot change a run being "
                     "resumed\n";
        return 2;
      }
    } else {
      spec = learn::load_experiment(a.experiment_file);
      apply_overrides(a, spec);
      if (!a.algorithm.empty() && a.algorithm != spec.algorithm) {
        spec.algorithm = a.algorithm;
        spec.optimizer_parameters = nlohmann::json::object();
      }
    }
  } catch (const config::ConfigError& e) {
    std::cerr << "imp learn: " << e.what() << "\n";
    return 2;
  }

  std::unique_ptr<learn::ExperimentSetup> setup_ptr;
  try {
    setup_ptr = std::make_unique<learn::ExperimentSetup>(spec);
  } catch (const config::ConfigError& e) {
    std::cerr << "imp learn: " << e.what() << "\n";
    return 2;
  }
  try {
    // The optimizer's parameters are checked before a run directory exists: a bad one is a
    // usage error (exit 2) that leaves nothing behind.
    learn::make_optimizer(spec.algorithm, setup_ptr->optimizer_settings());
  } catch (const std::invalid_argument& e) {
    std::cerr << "imp learn: " << (a.resume_dir.empty() ? a.experiment_file : run_dir + "/experiment.json")
              << ": $.optimizer: " << e.what() << "\n";
    return 2;
  }

  try {
    learn::ExperimentSetup& setup = *setup_ptr;
    if (run_dir.empty()) {
      run_dir = learn::new_run_directory(a.out_dir.empty() ? spec.output_dir : a.out_dir,
                                         spec.name);
      learn::write_json_atomically(run_dir + "/experiment.json", learn::experiment_to_json(spec));
    } else if (file_exists(run_dir + "/summary.json")) {
      const auto summary = config::load_json_file(run_dir + "/summary.json");
      if (summary.is_object() && summary.value("status", "") == "completed") {
        std::cerr << "imp learn: " << run_dir << " is already complete\n";
        std::cout << summary.dump(2) << "\n";
        return 0;
      }
    }
    std::cerr << "imp learn: " << spec.name << " (" << spec.algorithm << ", "
              << setup.policy().weight_count() << " weights, budget " << spec.budget
              << ") in " << run_dir << "\n";

    learn::InProcessEvaluator evaluator(setup);
    learn::LearnOptions options;
    options.run_dir = run_dir;
    options.resume = !a.resume_dir.empty();
    options.progress_interval_s = a.progress_interval;
    options.checkpoint_interval_s = a.checkpoint_interval;
    options.stop = &g_stop;
    if (!a.quiet) options.progress = [](const std::string& line) {
      std::cerr << "imp learn: " << line << "\n";
    };
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    const learn::LearnResult result = learn::learn(setup, evaluator, options);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);

    std::cout << config::load_json_file(run_dir + "/summary.json").dump(2) << "\n";
    if (result.interrupted) {
      std::cerr << "imp learn: interrupted; checkpoint written. Continue with: imp learn --resume "
                << run_dir << "\n";
    }
    if (result.no_valid_evaluation) {
      std::cerr << "imp learn: warning: completed with no valid evaluation: every episode failed ("
                << "first: " << result.first_failure << "); best is null. Check the scene, "
                << "the trajectory and the policy's output ranges\n";
      return 3;
    }
    return 0;
  } catch (const config::ConfigError& e) {
    std::cerr << "imp learn: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "imp learn: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace imp::cli
