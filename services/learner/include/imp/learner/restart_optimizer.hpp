#pragma once
// Restarts a local optimizer that stops before its budget, so that it uses the whole budget.
//
// A local method (BOBYQA, Nelder-Mead, Subplex) ends when it has converged or its simplex or
// trust region has collapsed; the remaining budget would be wasted. The wrapper then starts a
// fresh run of the same method at a uniform random point of the box (drawn from its own
// seeded RNG) with the remaining budget, and so on until the budget or the target is reached.
// best_x/best_value are the best over all runs. Ask/tell, speculation and parallelism are the
// inner optimizer's; candidates of a finished run that are still in flight are ignored when
// they return (they cannot be, for NLopt's one-at-a-time methods).
//
// save() holds the restart count, the evaluations of finished runs, the RNG, the best so far
// and the current run's settings and state; restore() rebuilds that run and restores it, so the
// continuation is bit-identical (NLopt's own restore replays the run's committed evaluations).

#include "imp/learner/optimizer.hpp"

#include <functional>
#include <memory>
#include <string>

namespace imp::learn {

using OptimizerFactory = std::function<std::unique_ptr<Optimizer>(const OptimizerSettings&)>;

/// `make` builds one run from settings (budget = what is left, seed and start per run).
std::unique_ptr<Optimizer> make_restarting(const std::string& name, OptimizerFactory make,
                                           const OptimizerSettings& settings);

}  // namespace imp::learn
