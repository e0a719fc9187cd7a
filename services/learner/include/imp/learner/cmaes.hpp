#pragma once
// CMA-ES (Hansen's covariance matrix adaptation evolution strategy, (mu/mu_w, lambda) with
// rank-one and rank-mu updates and cumulative step-size adaptation, as in Hansen, "The CMA
// Evolution Strategy: A Tutorial", 2016), behind the ask/tell interface, written here (no
// library).
//
// The search runs in box-normalised coordinates u in [0, 1]^n. A sample outside the box is
// projected onto it (clamped); the projected point is what is evaluated and what the update
// uses, so the mean never leaves the box.
//
// Parallelism: one generation is lambda independent samples, all asked at once (ask() returns
// them one after the other until the generation is out, then nothing until every value is
// back), so up to lambda workers are busy. The update needs the whole generation; tells may
// come in any order, and the committed run does not depend on that order or on the number of
// evaluators. Ties in the ranking are broken by sample index.
//
// Restarts: when the step size collapses (sigma * sqrt(max eig C) < tol_x), the covariance
// becomes ill-conditioned (> 1e14), or the generation's best values stay within tol_fun for
// 10 + 30 n / lambda generations, the strategy restarts at a uniform random mean with the
// initial step; with restart "ipop" (the default) every restart doubles lambda (IPOP-CMA-ES,
// Auger and Hansen 2005). The run ends at the budget or the target.
//
// save() captures mean, step size, covariance and its decomposition, evolution paths, the
// RNG and the current generation (samples and the values already told); restore() on a
// fresh optimizer of the same settings continues bit-identically, asking the samples whose
// values were missing again. Normal deviates come from the project's xoshiro256** through
// Box-Muller (std::log, std::sqrt, std::cos).
//
// parameters (all optional): initial_step (0.3, fraction of the box), population (lambda,
// default 4 + floor(3 ln n)), restart ("ipop" | "same" | "none", "ipop"), tol_x (1e-11),
// tol_fun (1e-12, relative to the largest |value| in the window, plus 1e-300).

#include "imp/learner/optimizer.hpp"

#include <memory>

namespace imp::learn {

std::unique_ptr<Optimizer> make_cmaes(const OptimizerSettings& settings);

}  // namespace imp::learn
