#pragma once
// Dynamic Hill Climbing (Yuret and de la Maza, 1993), as ../shared/docs/DHC.md describes.
//
// Inner loop: from the current point, try the largest of the step vectors (2n signed axis
// vectors plus one diagonal pair); a success moves there, doubles the vector if it also
// succeeded last time, shrinks its opposite, and adds the sum of the last two successful
// vectors (and its opposite) as the diagonal pair when an axis vector succeeded after another
// vector; a failure halves the vector. The climb
// ends at a local optimum when every vector is shorter than min_step.
// Outer loop: the next climb starts at a uniform random point or, with restart "diverse",
// far from all known optima (the best of `restart_candidates` random points by distance to
// its nearest optimum, initial step half that distance).
// The search runs in box-normalised coordinates u in [0, 1]^n; steps are fractions of the box.
//
// Parallelism: ask() may be called while candidates are in flight. Further candidates are
// speculative: the steps the sequential algorithm would take next if every pending candidate
// fails. Results are committed in ask order; a success discards the speculation after it
// (those values are ignored, and not counted against the budget). The committed run is
// therefore identical to the sequential one, whatever the number of evaluators and the order
// of the tells. The first evaluation of every climb is a barrier (nothing is speculated
// past it).
//
// parameters (all optional): initial_step (0.25), min_step (1e-5), restart ("uniform" |
// "diverse", "uniform"), restart_candidates (20), min_restart_step (0.01), diagonal (true),
// opposite ("relative" | "halve", "relative": how a success shrinks its opposite vector).
// Yuret's literal algorithm is {"restart": "diverse", "min_step": 1e-7, "opposite": "halve"}.

#include "imp/learner/optimizer.hpp"

#include <memory>

namespace imp::learn {

std::unique_ptr<Optimizer> make_dhc(const OptimizerSettings& settings);

}  // namespace imp::learn
