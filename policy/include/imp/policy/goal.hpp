#pragma once

#include <cmath>

namespace imp::policy {

/// Whether an objective is to be minimised or maximised.
enum class Goal { minimize, maximize };

/// Whether `value` does better than `bar`: finite, and greater when maximising (else smaller).
/// The rule DHC moves by, and so the one that makes a speculation chain's later candidates
/// moot (learner and worker must agree on it exactly).
inline bool does_better(double value, double bar, bool maximize) {
  return std::isfinite(value) && (maximize ? value > bar : value < bar);
}

}  // namespace imp::policy
