#pragma once
// NLopt's derivative-free optimizers behind the ask/tell interface. NLopt drives its own loop
// and calls an objective; here that loop runs on a worker thread that blocks in the objective
// until tell() supplies the value, so exactly one candidate is in flight at a time.
// NLopt's internal state cannot be saved: save() records the committed evaluations and
// restore() replays them to a fresh NLopt run (deterministic for a fixed seed), which then
// continues exactly where the saved run stopped.

#include "imp/learner/optimizer.hpp"

#include <memory>
#include <string>

namespace imp::learn {

/// algorithm: "bobyqa" (NLOPT_LN_BOBYQA) or "crs2_lm" (NLOPT_GN_CRS2_LM); also
/// "neldermead", "sbplx" for benchmarks. parameters: {"initial_step": fraction of the box}
/// (optional).
std::unique_ptr<Optimizer> make_nlopt_optimizer(const std::string& algorithm,
                                                const OptimizerSettings& settings);

}  // namespace imp::learn
