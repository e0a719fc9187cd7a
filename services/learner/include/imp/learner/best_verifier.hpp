#pragma once
// Results that cannot be forged into the best, even without DDS-Security: a result that
// would become the run's best is held back until a second worker reproduces it. Episodes
// are deterministic and workers of one build agree bit for bit, so any difference means one
// of the two lied (or runs another build). A third worker then decides: the worker that
// disagrees with the other two is no longer trusted. With no third worker, the candidate
// is committed as a failed evaluation ("not reproduced"): a forged best is never reported.
//
// Cost: one extra episode each time the best improves (plus one per disagreement); with a
// single worker nothing can be cross-checked and results pass unverified (counted). A result
// that beats the verified best but not a result whose check is under way waits without a
// check of its own: once that one is confirmed it is no longer a best, and is delivered; if
// that one fails, the best of those waiting is checked next. A population's results arrive
// many at a time (a worker holds a share's answers up to 0.5 s), and in the first generation
// each beat the verified best before any check came back: each was checked (97 extra
// episodes in a run of 288, population 96 on 2 workers; 6 now).
// No DDS here: the distributed evaluator (dds/dds_evaluator.cpp) sends what `Step::check`
// asks for through the Dispatcher, avoiding the workers named.

#include "imp/learner/evaluator.hpp"
#include "imp/policy/goal.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace imp::learn {

struct VerifierCounters {
  std::size_t checks = 0;          ///< extra episodes run to verify a best
  std::size_t confirmed = 0;       ///< bests reproduced bit for bit
  std::size_t not_reproduced = 0;  ///< committed as failed: no majority could be formed
  std::size_t unverified = 0;      ///< passed without a check: no other worker to ask
  std::size_t distrusted = 0;      ///< workers outvoted by two others
};

class BestVerifier {
 public:
  /// Ids of verification episodes: far above any optimizer's candidate ids.
  static constexpr std::uint64_t first_check_id = std::uint64_t{1} << 62;

  struct Check {
    std::uint64_t id = 0;
    std::vector<double> weights;
    std::set<std::string> avoid;  ///< workers that evaluated it already
  };
  struct Step {
    std::vector<EvaluationResult> deliver;  ///< to the optimizer, in this order
    std::optional<Check> check;             ///< an episode to send now
    std::vector<std::string> distrust;      ///< workers to stop using
    std::vector<std::string> log;
  };
  /// `can_check(avoid)`: whether a usable worker outside `avoid` exists now.
  using CanCheck = std::function<bool(const std::set<std::string>& avoid)>;

  explicit BestVerifier(policy::Goal goal, bool enabled = true) : goal_(goal), enabled_(enabled) {}

  bool is_check(std::uint64_t id) const { return id >= first_check_id; }
  /// A result the dispatcher delivered: an optimizer candidate's or a check's. `ok`: the
  /// worker's status was ok (other results never become the best and pass at once).
  Step on_result(const std::string& worker, EvaluationResult result, bool ok,
                 const CanCheck& can_check);
  /// A check that could not be placed (no other worker left): the candidate passes
  /// unverified, or fails when two workers already disagreed.
  Step on_check_abandoned(std::uint64_t check_id);
  /// Results still held for a check (they count as in flight for the learning loop).
  std::size_t held() const { return held_.size(); }
  const VerifierCounters& counters() const { return counters_; }

 private:
  struct Opinion {
    std::string worker;
    double value = 0.0;
    bool ok = false;
    physics::EpisodeSummary summary;
  };
  struct Held {
    EvaluationResult result;       ///< as the optimizer will receive it
    std::vector<Opinion> opinions;  ///< first: the worker that ran the candidate
    bool checking = false;          ///< a check is under way (else: waits behind one)
  };
  bool beats_best(double value) const;
  bool better(double a, double b) const;
  void accept(double value);
  Check next_check(std::uint64_t candidate, Held& h);
  /// Delivers the waiting results that no longer beat the verified best, and starts a check
  /// for the best of the others once no check under way covers it.
  void settle_waiting(Step& step);

  policy::Goal goal_;
  bool enabled_;
  bool best_known_ = false;
  double best_ = 0.0;
  std::uint64_t next_check_id_ = first_check_id;
  std::map<std::uint64_t, Held> held_;             ///< by candidate id
  std::map<std::uint64_t, std::uint64_t> checks_;  ///< check id -> candidate id
  VerifierCounters counters_;
};

}  // namespace imp::learn
