#pragma once
// A speculative candidate's place in its chain. DHC asks beyond its pending candidate by
// assuming that every pending one fails to improve on the current point; those asks form a
// chain, all measured against the same value (the current point's). Once a candidate of the
// chain does better than that value, every later one is moot: the sequential algorithm will
// discard it. A worker that runs the chain's candidates in order can see that the moment the
// better one ends and skip the rest instead of running episodes whose values will be thrown
// away (EpisodeRequest's CandidateRequest.chain, docs/services.md "Speculation").

#include <cstdint>
#include <limits>

namespace imp::learn {

struct Speculation {
  /// 0: not speculative (never skipped). Unique per learner run (incarnation).
  std::uint64_t chain = 0;
  /// The value to beat: the current point's (infinite when it has none yet).
  double beat = std::numeric_limits<double>::quiet_NaN();
  bool maximize = true;  ///< better means greater (else smaller)
  /// Which of the optimizer's independent runs asked it (independent_runs.hpp; 0: the only
  /// one). Each run has a chain of its own at a time; not sent to workers.
  std::uint32_t stream = 0;
};

}  // namespace imp::learn
