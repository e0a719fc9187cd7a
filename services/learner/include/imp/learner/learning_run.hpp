#pragma once
// The learning loop: optimizer <-> evaluator, with the run directory's files.
//
// Run directory (docs/learning-runs.md):
//   experiment.json   self-contained copy of the experiment (written by the caller)
//   evaluations.csv   one row per evaluation, in the order the values arrived
//   best.json         best weights, their impedance, value and episode summary
//   checkpoint.json   optimizer state + how much of evaluations.csv it covers (atomic)
//   summary.json      written at the end (completed or interrupted)
// Resuming truncates evaluations.csv to what the checkpoint covers and restores the
// optimizer, so a run killed at any instant and resumed ends bit-identical to an
// uninterrupted one.

#include "imp/learner/evaluator.hpp"
#include "imp/learner/experiment.hpp"

#include <atomic>
#include <functional>
#include <string>

namespace imp::learn {

struct LearnOptions {
  std::string run_dir;
  bool resume = false;                ///< continue from run_dir/checkpoint.json if present
  double progress_interval_s = 2.0;   ///< progress lines
  double checkpoint_interval_s = 1.0; ///< checkpoints (also at the end and on stop)
  std::function<void(const std::string&)> progress;  ///< receives progress lines
  /// Called with the same period as `progress`, with the numbers behind the line
  /// (evaluations/s of this process, evaluations in flight).
  std::function<void(const OptimizerProgress&, double rate, std::size_t in_flight)> on_progress;
  const std::atomic<bool>* stop = nullptr;           ///< set by a signal handler
};

/// A run whose first this-many results are all failed episodes (invalid input or diverged)
/// stops early with status "no_valid_evaluation": spending the rest of the budget on a scene
/// or policy that cannot produce a valid episode only hides the problem.
constexpr std::size_t kStopAfterInvalidResults = 50;

struct LearnResult {
  bool interrupted = false;
  /// No episode of the run (including before a resume) was valid: the run stopped early or
  /// ran its budget without one; best is null. The CLI exits 3 with a warning.
  bool no_valid_evaluation = false;
  std::string first_failure;  ///< the first failed episode's status and reason
  std::size_t evaluations = 0;
  double best_value = 0.0;
  std::vector<double> best_weights;
  double elapsed_s = 0.0;          ///< this process's share
  double evaluations_per_s = 0.0;  ///< this process's rate of committed evaluations
};

/// Runs to the budget or target (or until *stop); throws std::runtime_error on I/O errors.
LearnResult learn(ExperimentSetup& setup, Evaluator& evaluator, const LearnOptions& options);

}  // namespace imp::learn
