#pragma once
// Freezing and freeing degrees of freedom (issue 11 item 7, the paper's remark): learn the
// coordinates block by block (one joint's gains, the others frozen at their current best)
// instead of all at once, and count the evaluations each way needs to reach a value.
//
// A round visits every block in order; on each block the inner optimizer (any of
// make_optimizer's) searches only that block's coordinates, starting from the current best
// point, with `budget_per_block` evaluations; its best point is kept if it improves. Rounds
// repeat until the total budget is spent.

#include "imp/learner/optimizer.hpp"

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace imp::learn {

struct BlockwiseSettings {
  std::vector<std::vector<std::size_t>> blocks;  ///< coordinate indices, disjoint, each non-empty
  std::size_t budget_per_block = 50;
};

/// The best value after every evaluation, in order (the learning curve), for either method.
struct LearningTrace {
  std::vector<double> best_so_far;
  std::vector<double> best_x;
  double best_value = 0.0;
};

/// The optimizer over all coordinates at once (settings.budget evaluations).
LearningTrace learn_all_at_once(const std::string& algorithm, const OptimizerSettings& settings,
                                const std::function<double(const std::vector<double>&)>& f);

/// Block by block; settings.budget is the total, settings.start the first point (empty: the
/// box centre). Throws std::invalid_argument for bad blocks.
LearningTrace learn_blockwise(const std::string& algorithm, const OptimizerSettings& settings,
                              const BlockwiseSettings& blocks,
                              const std::function<double(const std::vector<double>&)>& f);

/// Evaluations until best_so_far first reaches `target` (in the goal's direction); 0 if never.
std::size_t evaluations_to_reach(const LearningTrace& trace, double target, Goal goal);

}  // namespace imp::learn
