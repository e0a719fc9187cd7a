#pragma once
// K independent runs of one algorithm inside one learner, evaluated at once.
//
// A sequential method (DHC, NLopt's local methods) keeps one candidate's value between each
// step and the next: however many workers it has, a success must come back before the next
// chain is asked, and on a 40 ms link that is one round trip per success. Several independent
// runs in one learner fill the workers with the asks of the others meanwhile; DHC.md names
// "several outer-loop restarts at once" as the way to parallelise DHC.
//
// Run i gets budget / K evaluations (the first budget % K runs one more), seed `seed` for run
// 0 and splitmix64 of (seed, i) for the others, and `start` for run 0 only (from the same
// start DHC's climbs would be identical; the others start at random points of the box). The
// best is the best over all runs. A target is refused: which run reaches it first, and what
// the others committed by then, would depend on timing.
//
// Determinism. Each run's committed sequence is its own sequential algorithm's, whatever order
// values come back in. The runs' commits are reported (take_resolved, progress, best) in one
// fixed interleaving: run 0's first, run 1's first, ..., run 0's second, ... (a finished run is
// left out). A run may commit ahead of its turn; its commit is then held and reported at its
// turn, so that evaluations.csv, the evaluation numbers and best.json are the embedded run's
// with any number of workers. Resolution::evaluation and ::best carry a held commit's number
// and best-so-far, which differ from the counts at the time of its tell.
//
// save() holds every run's state and the commits held; restore() asks the held ones again
// (their rows were never written) and reports them at their turn.

#include "imp/learner/optimizer.hpp"
#include "imp/learner/restart_optimizer.hpp"

#include <cstddef>
#include <memory>
#include <string>

namespace imp::learn {

/// The most runs one learner interleaves.
constexpr std::size_t kMaxIndependentRuns = 64;

/// Settings of run `index` of `runs` (budget share, seed, start), as described above.
OptimizerSettings independent_run_settings(const OptimizerSettings& settings, std::size_t runs,
                                           std::size_t index);

/// `runs` >= 2 independent runs of `make`. Throws std::invalid_argument when runs is outside
/// 2..kMaxIndependentRuns, larger than the budget, or a target is set.
std::unique_ptr<Optimizer> make_independent_runs(const std::string& name, std::size_t runs,
                                                 OptimizerFactory make,
                                                 const OptimizerSettings& settings);

}  // namespace imp::learn
