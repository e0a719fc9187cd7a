#pragma once
// Settings shared by the optimizer tests: the same bounds for every variable.

#include "imp/learner/optimizer.hpp"

#include <cstddef>
#include <cstdint>

namespace imp::test {

inline learn::OptimizerSettings box(std::size_t n, double lo, double hi, std::size_t budget,
                                    std::uint64_t seed = 1) {
  learn::OptimizerSettings s;
  s.lower.assign(n, lo);
  s.upper.assign(n, hi);
  s.budget = budget;
  s.seed = seed;
  return s;
}

}  // namespace imp::test
