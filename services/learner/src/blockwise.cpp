#include "imp/learner/blockwise.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace imp::learn {
namespace {

/// Better in the goal's direction; NaN is never better.
bool better(double a, double b, Goal goal) {
  if (!std::isfinite(a)) return false;
  if (!std::isfinite(b)) return true;
  return goal == Goal::maximize ? a > b : a < b;
}

struct Recorder {
  Goal goal;
  LearningTrace trace;
  double best = std::numeric_limits<double>::quiet_NaN();
  void record(double v, const std::vector<double>& x) {
    if (better(v, best, goal)) {
      best = v;
      trace.best_x = x;
    }
    trace.best_so_far.push_back(best);
  }
};

}  // namespace

LearningTrace learn_all_at_once(const std::string& algorithm, const OptimizerSettings& settings,
                                const std::function<double(const std::vector<double>&)>& f) {
  Recorder rec{settings.goal, {}};
  auto opt = make_optimizer(algorithm, settings);
  run_sequential(*opt, [&](const std::vector<double>& x) {
    const double v = f(x);
    rec.record(v, x);
    return v;
  });
  rec.trace.best_value = rec.best;
  return rec.trace;
}

LearningTrace learn_blockwise(const std::string& algorithm, const OptimizerSettings& settings,
                              const BlockwiseSettings& b,
                              const std::function<double(const std::vector<double>&)>& f) {
  const std::size_t n = settings.lower.size();
  if (b.blocks.empty()) throw std::invalid_argument("blockwise: no blocks");
  if (b.budget_per_block < 2) throw std::invalid_argument("blockwise: budget_per_block < 2");
  std::vector<bool> seen(n, false);
  for (const auto& block : b.blocks) {
    if (block.empty()) throw std::invalid_argument("blockwise: an empty block");
    for (std::size_t i : block) {
      if (i >= n || seen[i]) throw std::invalid_argument("blockwise: blocks must be disjoint indices < n");
      seen[i] = true;
    }
  }
  std::vector<double> current = settings.start;
  if (current.empty()) {
    current.resize(n);
    for (std::size_t i = 0; i < n; ++i) current[i] = 0.5 * (settings.lower[i] + settings.upper[i]);
  }
  Recorder rec{settings.goal, {}};
  double current_value = f(current);
  rec.record(current_value, current);
  std::size_t round = 0;
  while (rec.trace.best_so_far.size() < settings.budget) {
    for (std::size_t bi = 0; bi < b.blocks.size(); ++bi) {
      const std::size_t left = settings.budget - rec.trace.best_so_far.size();
      if (left < 2) break;
      const auto& block = b.blocks[bi];
      OptimizerSettings s = settings;
      s.lower.clear();
      s.upper.clear();
      s.start.clear();
      for (std::size_t i : block) {
        s.lower.push_back(settings.lower[i]);
        s.upper.push_back(settings.upper[i]);
        s.start.push_back(current[i]);
      }
      s.budget = std::min(b.budget_per_block, left);
      s.target.reset();
      // A different seed per block and round, so that restarts do not repeat.
      s.seed = settings.seed * 1000003ULL + round * 101ULL + bi;
      auto opt = make_optimizer(algorithm, s);
      std::vector<double> x = current;
      run_sequential(*opt, [&](const std::vector<double>& sub) {
        for (std::size_t k = 0; k < block.size(); ++k) x[block[k]] = sub[k];
        const double v = f(x);
        rec.record(v, x);
        return v;
      });
      if (better(opt->best_value(), current_value, settings.goal)) {
        current_value = opt->best_value();
        const std::vector<double> sub = opt->best_x();
        for (std::size_t k = 0; k < block.size(); ++k) current[block[k]] = sub[k];
      }
    }
    ++round;
  }
  rec.trace.best_value = rec.best;
  return rec.trace;
}

std::size_t evaluations_to_reach(const LearningTrace& trace, double target, Goal goal) {
  for (std::size_t i = 0; i < trace.best_so_far.size(); ++i) {
    const double v = trace.best_so_far[i];
    if (std::isfinite(v) && (goal == Goal::maximize ? v >= target : v <= target)) return i + 1;
  }
  return 0;
}

}  // namespace imp::learn
