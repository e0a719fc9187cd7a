// Benchmark (not a test): the learner's overhead. Evaluations per second of the learning loop
// (learn() with the in-process evaluator, writing evaluations.csv and checkpoints) against
// bare episodes per second of the episode runner with the same scene, trajectory and policy,
// measured side by side in one run. Target: ratio >= 0.95.
//   learner_overhead_bench [--experiment FILE] [--episodes N] [--reps R]
#include "bench_options.hpp"
#include "imp/learner/evaluator.hpp"
#include "imp/learner/experiment.hpp"
#include "imp/learner/learning_run.hpp"
#include "imp/learner/run_files.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string experiment = std::string(IMP_SOURCE_DIR) + "/deploy/experiments/config1-kp.json";
  std::size_t episodes = 600;
  int reps = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "learner_overhead_bench [--experiment FILE] [--episodes N] [--reps R]\n"
          "Evaluations/s of the learning loop vs bare episodes/s of the runner, same inputs.\n");
      return 0;
    } else if (a == "--experiment" && i + 1 < argc) {
      experiment = argv[++i];
    } else if (a == "--episodes" && i + 1 < argc) {
      episodes = static_cast<std::size_t>(
          bench::integer_option("learner_overhead_bench", "--episodes", argv[++i], 1, 100000000));
    } else if (a == "--reps" && i + 1 < argc) {
      reps = static_cast<int>(
          bench::integer_option("learner_overhead_bench", "--reps", argv[++i], 1, 1000));
    } else if (a == "--experiment" || a == "--episodes" || a == "--reps") {
      std::fprintf(stderr, "learner_overhead_bench: %s needs a value\n", argv[i]);
      return 2;
    } else {
      std::fprintf(stderr, "learner_overhead_bench: unknown argument '%s' (see --help)\n", argv[i]);
      return 2;
    }
  }

  imp::learn::ExperimentSpec spec = imp::learn::load_experiment(experiment);
  spec.budget = episodes;
  imp::learn::ExperimentSetup setup(spec);
  const std::vector<double> weights(setup.policy().weight_count(), 0.1);
  const std::string dir =
      (std::filesystem::temp_directory_path() / "imp_learner_overhead_bench").string();

  std::vector<double> bare, loop;
  for (int r = 0; r < reps + 1; ++r) {  // the first repetition warms up and is dropped
    auto t0 = Clock::now();
    double sink = 0.0;
    for (std::size_t k = 0; k < episodes; ++k) sink += setup.evaluate(weights).value;
    const double bare_s = std::chrono::duration<double>(Clock::now() - t0).count();

    std::filesystem::remove_all(dir);
    imp::learn::make_directories(dir);
    imp::learn::InProcessEvaluator evaluator(setup);
    imp::learn::LearnOptions options;
    options.run_dir = dir;
    t0 = Clock::now();
    const imp::learn::LearnResult result = imp::learn::learn(setup, evaluator, options);
    const double loop_s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (r == 0) continue;
    bare.push_back(static_cast<double>(episodes) / bare_s);
    loop.push_back(static_cast<double>(result.evaluations) / loop_s);
    std::printf("rep %d: bare %.1f episodes/s, learn %.1f evaluations/s (sink %g)\n", r,
                bare.back(), loop.back(), sink);
  }
  std::filesystem::remove_all(dir);
  const double b = median(bare), l = median(loop);
  std::printf("\n%s, %zu episodes, median of %d\n", spec.name.c_str(), episodes, reps);
  std::printf("| measure | per second |\n|---|---|\n| bare runner | %.1f |\n| imp learn loop | %.1f |\n",
              b, l);
  std::printf("ratio learn/bare = %.3f (target >= 0.95)\n", l / b);
  return 0;
}
