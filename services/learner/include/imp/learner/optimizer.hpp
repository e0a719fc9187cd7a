#pragma once
// The optimizer interface (ask/tell), so that the learner can evaluate candidates on many
// simulators at once and compare methods: DHC (the paper's), and NLopt's BOBYQA and CRS2_LM.
//
// Contract:
// - ask() returns a candidate to evaluate, or nothing when none can be proposed now (all
//   remaining work waits for tells) or the run is done.
// - tell(id, value) gives a candidate's value back; tells may come in any order. A tell for
//   a candidate the optimizer no longer needs (a discarded speculation) is accepted and
//   ignored. Non-finite values count as the worst possible value.
// - The same settings give the same sequence of committed evaluations on any machine, however
//   many candidates are in flight and in whatever order their values return.
// - save() captures the whole committed state; restore() on a fresh optimizer of the same
//   settings continues exactly. Candidates in flight at save() are asked again after restore().

#include "imp/learner/speculation.hpp"
#include "imp/policy/goal.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace imp::learn {

using policy::Goal;

struct OptimizerSettings {
  Goal goal = Goal::minimize;
  std::vector<double> lower;  ///< box constraints; every asked point lies inside
  std::vector<double> upper;
  std::size_t budget = 1000;     ///< committed evaluations before done()
  std::optional<double> target;  ///< done() once the best value reaches it
  std::uint64_t seed = 1;
  std::vector<double> start;  ///< first point (empty: drawn at random inside the box)
  /// Algorithm-specific parameters (DHC: initial_step, min_step, restart, ...), validated by
  /// the algorithm; unknown keys are errors.
  nlohmann::json parameters = nlohmann::json::object();
};

struct Candidate {
  std::uint64_t id = 0;
  std::vector<double> x;
  Speculation speculation{};  ///< its chain, for a speculative ask (speculation.hpp)
};

struct OptimizerProgress {
  std::size_t evaluations = 0;       ///< committed (those the sequential algorithm uses)
  std::size_t evaluations_asked = 0; ///< including speculative ones that were discarded
  double best_value = 0.0;           ///< meaningful once evaluations > 0
  double current_value = 0.0;        ///< value at the current search point
  double step_size = 0.0;            ///< largest step, as a fraction of the box
  std::size_t restarts = 0;
};

/// What became of a told candidate: its value was used by the sequential algorithm
/// (committed), or a speculation that an earlier success made unnecessary (discarded).
struct Resolution {
  std::uint64_t id = 0;
  bool committed = true;
  /// For a commit reported after later tells (independent_runs.hpp): its committed evaluation
  /// number and the best value so far including it. 0: the counts after the candidate's tell.
  std::size_t evaluation = 0;
  double best = 0.0;
};

class Optimizer {
 public:
  virtual ~Optimizer() = default;
  virtual std::string name() const = 0;
  virtual std::optional<Candidate> ask() = 0;
  virtual void tell(std::uint64_t id, double value) = 0;
  virtual bool done() const = 0;
  virtual OptimizerProgress progress() const = 0;
  virtual std::vector<double> best_x() const = 0;
  virtual double best_value() const = 0;
  /// Candidates whose fate was settled since the last call (also ids asked but not told yet,
  /// when a success discards them). Nothing (the default): every tell commits at once.
  virtual std::optional<std::vector<Resolution>> take_resolved() { return std::nullopt; }
  /// How many candidates it asks together and needs every value of before asking again (a
  /// population method's generation); 1 for a sequential method, also a speculative one
  /// (its extra asks may be discarded). Evaluators use it to send a generation at once.
  virtual std::size_t generation_size() const { return 1; }
  /// True when every committed Resolution carries its evaluation number and best so far, so
  /// that values may be told as they arrive (independent runs); false: the learner tells
  /// values in ask order and numbers rows by progress() after each tell.
  virtual bool numbers_commits() const { return false; }
  virtual nlohmann::json save() const = 0;
  virtual void restore(const nlohmann::json& state) = 0;
};

/// "dhc", "bobyqa", "crs2_lm". Throws std::invalid_argument for an unknown name or bad
/// settings (sizes, lower >= upper, start outside the box, bad parameters).
std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm,
                                          const OptimizerSettings& settings);

/// Runs an optimizer to the end with a sequential objective (tests, benchmarks).
void run_sequential(Optimizer& optimizer, const std::function<double(const std::vector<double>&)>& f);

}  // namespace imp::learn
