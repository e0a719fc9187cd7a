// matching_bench: evaluations each optimizer needs on the impedance-matching problems with a
// known answer (docs/impedance-matching.md), median and worst over seeds. Not a ctest test.
//
// Each run searches u = (ln kp, ln kd) of the learned joint in a box spanning 100x in each gain
// (the experiments' ranges), maximising the energy transferred, and stops once the best point
// so far has both gains within 1% of the episode's optimum. The reference optimum is the
// discrete linear model's (tools/impedance_match.py --discrete), which the physics matches
// to 0.01% (science_test MatchingDiscrete). Also counted: the first evaluation whose value is
// within 1% of the optimum's value (a much looser criterion: the peak is flat).
//
// A second table runs the paper's configuration 1 (deploy/experiments/config1-kp.json: the
// three kp of the paper's arm, the paper's mean elastic energy) through the experiment's own
// setup. Its optimum is the soft corner of the search box (the objective grows as every joint
// gets softer, README "What this says"), so the reference is the value at that corner and the
// count is evaluations to within 1% of it.
//
//   matching_bench [--seeds N] [--budget N] [--only NAME]
#include "../../unit/science/matching_problem.hpp"

#include "imp/learner/experiment.hpp"
#include "imp/learner/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using imp::test::Gains;
using imp::test::MatchingProblem;

struct Problem {
  const char* scene;
  const char* trajectory;
  std::size_t joint;
  Gains optimum;  // tools/impedance_match.py SCENE TRAJ [--joint J0] --discrete
  double kp_lo, kp_hi, kd_lo, kd_hi;
};

const Problem kProblems[] = {
    {"match-1dof", "match-1dof", 0, {19.7716, 2.02231}, 2, 200, 0.2, 20},
    {"match-1dof-gravity", "match-1dof", 0, {24.6766, 2.02231}, 2, 200, 0.2, 20},
    {"match-3link", "match-3link", 0, {1857.38, 513.488}, 200, 20000, 20, 2000},
    {"match-1dof-body", "match-1dof", 0, {26.8312, 1.73312}, 2, 200, 0.2, 20},
};

struct Method {
  const char* label;
  const char* algorithm;
  const char* parameters;
};

const Method kMethods[] = {
    {"DHC", "dhc", "{}"},
    {"DHC step 0.05", "dhc", R"({"initial_step": 0.05})"},
    {"DHC Yuret", "dhc", R"({"restart": "diverse", "min_step": 1e-7, "opposite": "halve"})"},
    {"BOBYQA (restarts)", "bobyqa", "{}"},
    {"Nelder-Mead (restarts)", "neldermead", "{}"},
    {"CRS2_LM", "crs2_lm", "{}"},
    {"CMA-ES", "cmaes", "{}"},
};

struct Outcome {
  std::size_t to_gains = 0;  // 0: not reached within the budget
  std::size_t to_value = 0;
};

Outcome run(MatchingProblem& problem, const Problem& p, const Method& m, std::uint64_t seed,
            std::size_t budget, double optimum_value) {
  imp::learn::OptimizerSettings s;
  s.goal = imp::learn::Goal::maximize;
  s.lower = {std::log(p.kp_lo), std::log(p.kd_lo)};
  s.upper = {std::log(p.kp_hi), std::log(p.kd_hi)};
  s.budget = budget;
  s.seed = seed;
  s.parameters = nlohmann::json::parse(m.parameters);
  auto opt = imp::learn::make_optimizer(m.algorithm, s);
  Outcome out;
  std::size_t n = 0;
  double best = -1e300;
  std::vector<double> best_u;
  while (!opt->done()) {
    const auto c = opt->ask();
    if (!c) break;
    const double v = problem.energy({std::exp(c->x[0]), std::exp(c->x[1])});
    opt->tell(c->id, v);
    ++n;
    if (std::isfinite(v) && v > best) {
      best = v;
      best_u = c->x;
    }
    if (!out.to_value && best >= 0.99 * optimum_value) out.to_value = n;
    if (!best_u.empty() && std::fabs(std::exp(best_u[0]) / p.optimum.kp - 1) <= 0.01 &&
        std::fabs(std::exp(best_u[1]) / p.optimum.kd - 1) <= 0.01) {
      out.to_gains = n;
      break;
    }
  }
  return out;
}

std::string cell(std::vector<std::size_t> v, std::size_t seeds) {
  std::vector<std::size_t> ok;
  for (std::size_t x : v) if (x) ok.push_back(x);
  if (ok.empty()) return "- (0/" + std::to_string(seeds) + ")";
  std::sort(ok.begin(), ok.end());
  const double median = ok.size() % 2 ? static_cast<double>(ok[ok.size() / 2])
                                      : 0.5 * static_cast<double>(ok[ok.size() / 2 - 1] + ok[ok.size() / 2]);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%g / %s (%zu/%zu)", median,
                ok.size() == seeds ? std::to_string(ok.back()).c_str() : "-", ok.size(), seeds);
  return buf;
}

// Evaluations to the value within 1% of `reference` (0: not within the budget).
std::size_t to_value(imp::learn::ExperimentSetup& setup, const Method& m, std::uint64_t seed,
                     double reference) {
  imp::learn::OptimizerSettings s = setup.optimizer_settings();
  s.seed = seed;
  s.target.reset();
  s.parameters = nlohmann::json::parse(m.parameters);
  auto opt = imp::learn::make_optimizer(m.algorithm, s);
  std::size_t n = 0;
  while (!opt->done()) {
    const auto c = opt->ask();
    if (!c) break;
    const double v = setup.evaluate(c->x).value;
    opt->tell(c->id, v);
    ++n;
    if (std::isfinite(v) && v >= 0.99 * reference) return n;
  }
  return 0;
}

void configuration1_table(std::size_t seeds) {
  const auto spec = imp::learn::load_experiment(IMP_SOURCE_DIR "/deploy/experiments/config1-kp.json");
  imp::learn::ExperimentSetup setup(spec);
  const auto settings = setup.optimizer_settings();
  // The soft corner: every weight at its lower bound maps every kp to (near) its lower bound.
  const double reference = setup.evaluate(settings.lower).value;
  std::printf("\nConfiguration 1 (config1-kp: kp of 3 joints, mean elastic energy, budget %zu): "
              "evaluations to within 1%% of the soft corner's %.2f J, median / worst "
              "(successes/seeds), seeds 1-%zu\n\n| method | config1-kp: value 1%% |\n|---|---|\n",
              static_cast<std::size_t>(settings.budget), reference, seeds);
  for (const Method& m : kMethods) {
    std::vector<std::size_t> counts;
    for (std::uint64_t seed = 1; seed <= seeds; ++seed) counts.push_back(to_value(setup, m, seed, reference));
    std::printf("| %s | %s |\n", m.label, cell(counts, seeds).c_str());
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t seeds = 10, budget = 1000;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: matching_bench [--seeds N] [--budget N] [--only SCENE]\n"
                  "Evaluations to both gains within 1%% of the impedance-matching optimum (and to\n"
                  "the value within 1%%), per optimizer: median / worst over seeds 1..N; then the\n"
                  "paper's configuration 1 (--only config1-kp runs only that table).\n");
      return 0;
    }
    if ((a == "--seeds" || a == "--budget" || a == "--only") && i + 1 < argc) {
      const std::string v = argv[++i];
      if (a == "--only") {
        only = v;
        continue;
      }
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || n < 1 || n > 1000000) {
        std::fprintf(stderr, "matching_bench: %s expects a positive integer, got '%s'\n", a.c_str(), v.c_str());
        return 2;
      }
      (a == "--seeds" ? seeds : budget) = static_cast<std::size_t>(n);
      continue;
    }
    std::fprintf(stderr, "matching_bench: unknown argument '%s' (see --help)\n", a.c_str());
    return 2;
  }
  if (only == "config1-kp") {
    configuration1_table(seeds);
    return 0;
  }
  std::printf("Evaluations to both gains within 1%% of the optimum | to the value within 1%%: "
              "median / worst (successes/seeds), seeds 1-%zu, budget %zu\n\n", seeds, budget);
  std::printf("| method |");
  for (const Problem& p : kProblems) {
    if (!only.empty() && only != p.scene) continue;
    std::printf(" %s: gains 1%% | %s: value 1%% |", p.scene, p.scene);
  }
  std::printf("\n|---|");
  for (const Problem& p : kProblems) {
    if (!only.empty() && only != p.scene) continue;
    std::printf("---|---|");
  }
  std::printf("\n");
  std::vector<MatchingProblem> problems;
  std::vector<double> optimum_values;
  for (const Problem& p : kProblems) {
    problems.emplace_back(p.scene, p.trajectory, p.joint);
    optimum_values.push_back(problems.back().energy(p.optimum));
  }
  for (const Method& m : kMethods) {
    std::printf("| %s |", m.label);
    for (std::size_t k = 0; k < std::size(kProblems); ++k) {
      const Problem& p = kProblems[k];
      if (!only.empty() && only != p.scene) continue;
      std::vector<std::size_t> gains, value;
      for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
        const Outcome o = run(problems[k], p, m, seed, budget, optimum_values[k]);
        gains.push_back(o.to_gains);
        value.push_back(o.to_value);
      }
      std::printf(" %s | %s |", cell(gains, seeds).c_str(), cell(value, seeds).c_str());
      std::fflush(stdout);
    }
    std::printf("\n");
  }
  if (only.empty()) configuration1_table(seeds);
  return 0;
}
