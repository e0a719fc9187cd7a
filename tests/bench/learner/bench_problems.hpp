#pragma once
// The optimizer benchmarks' problems: De Jong's F1-F5 and the paper's function approximation
// with a 1-5-1 network. Every problem is a pure function of (x, evaluation index), so all
// methods see exactly the same values, on any machine.

#include "imp/policy/network.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace bench {

struct Problem {
  std::string name;   ///< e.g. "F1 sphere n=10"
  std::string key;    ///< short, for file names: "f1_10"
  std::vector<double> lower, upper;  ///< the box (also the DHC/NLopt bounds)
  std::vector<double> start_lower, start_upper;  ///< where start points are drawn
  /// What the optimizer sees for the k-th evaluation (k from 0) of run `seed`.
  std::function<double(const std::vector<double>& x, std::size_t k, std::uint64_t seed)> observe;
  /// The value the targets are judged on (noise-free; equals observe() for most problems).
  std::function<double(const std::vector<double>& x)> score;
  std::vector<double> targets;  ///< ascending difficulty: the last one stops a run
  std::size_t budget = 10000;   ///< evaluations per run (restarts included)
  bool noisy = false;           ///< targets are checked on score(), not given to the optimizer
};

double sphere(const std::vector<double>& x);        ///< F1: sum x_i^2
double rosenbrock(const std::vector<double>& x);    ///< F2: 100 (x1 - x0^2)^2 + (1 - x0)^2
double step(const std::vector<double>& x);          ///< F3: 6 n + sum floor(x_i), min 0
double quartic(const std::vector<double>& x);       ///< F4 without noise: sum (i+1) x_i^4
double foxholes(const std::vector<double>& x);      ///< F5: Shekel's foxholes, min ~0.998004
constexpr double kFoxholesMinimum = 0.998003837794449;

/// N(0, 1) for evaluation k of run `seed` (Box-Muller on imp::Xoshiro256).
double gaussian_noise(std::uint64_t seed, std::size_t k);

/// F1 n=3,10,30; F2; F3; F4; F5, with the targets and budgets of docs/optimizer-benchmarks.md.
/// budget_scale multiplies every budget (--quick uses < 1).
std::vector<Problem> de_jong_problems(double budget_scale);

/// The paper's function approximation: f(x) = sin 2x + 2 exp(-16 x^2), x in [-1, 1].
struct FitData {
  std::vector<double> x, y;  ///< 101 evenly spaced samples
  imp::policy::FeedForwardNetwork net{{1, 5, 1}, imp::policy::Activation::linear};
  FitData();
  double target_function(double x) const;
  /// Mean squared error of the network over the samples.
  double mse(const std::vector<double>& w) const;
  /// MSE and its exact gradient (back-propagation, summed over the samples).
  double mse_gradient(const std::vector<double>& w, std::vector<double>& grad) const;
};

/// The network problem: 16 weights in [-10, 10], starts in [-1, 1], targets MSE 1e-2, 1e-3.
Problem network_problem(const FitData& data, std::size_t budget);

}  // namespace bench
