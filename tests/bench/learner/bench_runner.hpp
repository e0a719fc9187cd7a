#pragma once
// Runs one method on one problem from one start point, counting evaluations to each target.

#include "bench_problems.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace bench {

struct Method {
  std::string label;      ///< column header
  std::string algorithm;  ///< make_optimizer name, or "lbfgs" (exact gradients, network only)
  nlohmann::json parameters = nlohmann::json::object();
};

constexpr std::size_t kNotReached = std::numeric_limits<std::size_t>::max();

struct RunResult {
  std::vector<std::size_t> evaluations_to;  ///< per target: 1-based evaluation, or kNotReached
  std::size_t evaluations = 0;              ///< used (restarts included)
  std::size_t restarts = 0;  ///< fresh starts after the first (bench restarts + DHC climbs)
  double best_score = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
  std::vector<double> trace;  ///< best score so far after each evaluation (if recorded)
};

/// One run. Local NLopt methods that stop on their own before the budget (converged, simplex
/// collapsed) are restarted from a uniform random point in the start box with the remaining
/// budget; DHC restarts internally. `record_trace` fills RunResult::trace.
RunResult run_method(const Method& method, const Problem& problem, std::uint64_t seed,
                     const std::vector<double>& start, bool record_trace);

/// L-BFGS (NLopt LD_LBFGS) on the network's MSE with exact gradients; evaluations count
/// objective+gradient calls. Restarts like run_method.
RunResult run_lbfgs(const FitData& data, const Problem& problem, std::uint64_t seed,
                    const std::vector<double>& start, bool record_trace);

/// Start point for `seed`: uniform in the problem's start box (imp::Xoshiro256).
std::vector<double> start_point(const Problem& problem, std::uint64_t seed);

}  // namespace bench
