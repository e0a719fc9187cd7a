// K independent runs interleaved in one fixed order (see independent_runs.hpp).
#include "imp/learner/independent_runs.hpp"
#include "imp/learner/saved_state.hpp"

#include "imp/common/random.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace imp::learn {
namespace {

// JSON has no NaN or infinity: a value is written as a number, or null for anything else (a
// failed episode's value counts as the worst possible whatever it was).
nlohmann::json value_to_json(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
double value_from_json(const nlohmann::json& j, const std::string& what) {
  if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!j.is_number()) throw std::invalid_argument("saved state: " + what + ": expected a number or null");
  return j.get<double>();
}

class IndependentRuns final : public Optimizer {
 public:
  IndependentRuns(std::string name, std::size_t runs, OptimizerFactory make,
                  const OptimizerSettings& settings)
      : name_(std::move(name)), make_(std::move(make)), settings_(settings), runs_(runs) {
    for (std::size_t i = 0; i < runs; ++i) {
      run_.push_back(Run{make_(independent_run_settings(settings_, runs, i))});
    }
  }

  std::string name() const override { return name_; }
  std::size_t generation_size() const override { return run_.front().optimizer->generation_size(); }
  bool numbers_commits() const override { return true; }

  std::optional<Candidate> ask() override {
    if (done()) return std::nullopt;
    // Commits held at a save are asked again first: their rows were never written.
    // (Counted, so that the commits waiting for their turn are not walked on every ask.)
    for (std::size_t i = 0; unasked_held_ > 0 && i < runs_; ++i) {
      for (Held& h : run_[i].held) {
        if (h.outer_id != 0) continue;
        --unasked_held_;
        h.outer_id = next_id_++;
        asked_.emplace(h.outer_id, Asked{i, 0, h.x, true});
        ++run_[i].outstanding;
        return Candidate{h.outer_id, h.x};
      }
    }
    // The run with the fewest candidates out asks first: each run's next real step goes
    // before another run's speculation. Ties rotate, from the run after the last one asked.
    // A run that has nothing to ask is passed over for the next in that order (sorted once,
    // not searched again after each run that gave nothing).
    order_.clear();  // (candidates out, place in the rotation)
    for (std::size_t k = 0; k < runs_; ++k) {
      const Run& r = run_[(ask_cursor_ + k) % runs_];
      if (!r.exhausted && !r.optimizer->done()) order_.emplace_back(r.outstanding, k);
    }
    std::sort(order_.begin(), order_.end());
    for (const auto& [out, k] : order_) {
      const std::size_t pick = (ask_cursor_ + k) % runs_;
      auto c = run_[pick].optimizer->ask();
      run_[pick].last = run_[pick].optimizer->progress();
      if (!c) {
        run_[pick].exhausted = true;  // until its next tell
        continue;
      }
      ask_cursor_ = (pick + 1) % runs_;
      const std::uint64_t id = next_id_++;
      Run& r = run_[pick];
      r.outer_of.emplace(c->id, id);
      ++r.outstanding;
      ++asked_count_;
      Speculation s = c->speculation;
      // Chains are unique per learner run: the runs' own chains are spread over K.
      if (s.chain != 0) s.chain = (s.chain - 1) * runs_ + pick + 1;
      s.stream = static_cast<std::uint32_t>(pick);
      asked_.emplace(id, Asked{pick, c->id, c->x, false});
      if (!r.reports_resolutions) r.ask_order.push_back(id);
      return Candidate{id, std::move(c->x), s};
    }
    return std::nullopt;
  }

  void tell(std::uint64_t id, double value) override {
    const auto it = asked_.find(id);
    if (it == asked_.end()) {
      if (id < next_id_) return;  // settled already (discarded, or told twice)
      throw std::invalid_argument(name_ + ": tell for candidate " + std::to_string(id) +
                                  ", which was never asked");
    }
    Asked& a = it->second;
    Run& r = run_[a.run];
    if (a.replay) {
      for (Held& h : r.held) {
        if (h.outer_id != id) continue;
        h.told = true;
        h.value = value;
      }
      release();
      return;
    }
    if (a.told) return;
    a.told = true;
    a.value = value;
    r.exhausted = false;
    if (!r.reports_resolutions) {
      // Its tells commit at once, in the order they come: told in the run's ask order, as the
      // learner tells a single run, so that its commits do not follow the workers' timing.
      while (!r.ask_order.empty()) {
        const auto front = asked_.find(r.ask_order.front());
        if (front == asked_.end() || !front->second.told) break;
        r.ask_order.pop_front();
        r.optimizer->tell(front->second.inner_id, front->second.value);
        r.last = r.optimizer->progress();
        r.outer_of.erase(front->second.inner_id);
        r.held.push_back(Held{front->first, front->second.x, front->second.value, true});
      }
      release();
      return;
    }
    r.optimizer->tell(a.inner_id, value);
    r.last = r.optimizer->progress();
    auto settled = r.optimizer->take_resolved();
    if (!settled) settled = std::vector<Resolution>{Resolution{a.inner_id, true}};
    for (const Resolution& s : *settled) {
      const auto outer = r.outer_of.find(s.id);
      if (outer == r.outer_of.end()) continue;
      const std::uint64_t outer_id = outer->second;
      r.outer_of.erase(outer);
      const auto asked = asked_.find(outer_id);
      if (asked == asked_.end()) continue;
      if (s.committed) {
        r.held.push_back(Held{outer_id, asked->second.x, asked->second.value, true});
        continue;  // reported at its turn (release), with its mapping
      }
      resolved_.push_back(Resolution{outer_id, false});
      asked_.erase(asked);
      --r.outstanding;
    }
    release();
  }

  bool done() const override {
    for (std::size_t i = 0; i < runs_; ++i) {
      if (!finished(i)) return false;
    }
    return true;
  }

  OptimizerProgress progress() const override {
    OptimizerProgress p;
    p.evaluations = reported_;
    p.evaluations_asked = asked_count_;
    p.best_value = best_value_;
    for (const Run& r : run_) {
      const OptimizerProgress& q = r.last;
      p.step_size = std::max(p.step_size, q.step_size);
      p.restarts += q.restarts;
    }
    p.current_value = run_[best_run_].last.current_value;
    return p;
  }

  std::vector<double> best_x() const override { return have_best_ ? best_x_ : std::vector<double>{}; }
  double best_value() const override { return best_value_; }

  std::optional<std::vector<Resolution>> take_resolved() override {
    std::vector<Resolution> out;
    out.swap(resolved_);
    return out;
  }

  nlohmann::json save() const override {
    nlohmann::json runs = nlohmann::json::array();
    for (const Run& r : run_) {
      nlohmann::json held = nlohmann::json::array();
      for (const Held& h : r.held) held.push_back({{"x", h.x}, {"value", value_to_json(h.value)}});
      runs.push_back({{"state", r.optimizer->save()}, {"reported", r.reported}, {"held", held}});
    }
    return {{"algorithm", name_},
            {"wrapper", "independent_runs"},
            {"runs", runs},
            {"dimension", settings_.lower.size()},
            {"reported", reported_},
            {"turn", turn_},
            {"best_x", best_x_},
            {"best_value", value_to_json(best_value_)},
            {"have_best", have_best_},
            {"best_run", best_run_},
            {"next_id", next_id_},
            {"asked", asked_count_}};
  }

  void restore(const nlohmann::json& j) override {
    if (!j.is_object() || j.value("wrapper", "") != "independent_runs" ||
        j.value("algorithm", "") != name_ ||
        saved::integer_or<std::size_t>(j, "dimension", 0) != settings_.lower.size() ||
        !j.contains("runs") || !j.at("runs").is_array() || j.at("runs").size() != runs_) {
      throw std::invalid_argument(name_ + ": the saved state is not one of " + std::to_string(runs_) +
                                  " independent " + name_ + " runs of this dimension");
    }
    std::vector<Run> restored;
    std::size_t unasked = 0;
    for (std::size_t i = 0; i < runs_; ++i) {
      const auto& s = j.at("runs").at(i);
      Run r{make_(independent_run_settings(settings_, runs_, i))};
      r.optimizer->restore(s.at("state"));
      r.last = r.optimizer->progress();
      r.reported = saved::integer<std::size_t>(s, "reported");
      if (!s.contains("held") || !s.at("held").is_array()) {
        throw std::invalid_argument("saved state: runs[" + std::to_string(i) + "].held: expected an array");
      }
      for (const auto& h : s.at("held")) {
        ++unasked;
        r.held.push_back(Held{0, h.at("x").get<std::vector<double>>(),
                              value_from_json(h.at("value"), "held value"), false});
        ++r.outstanding;
      }
      if (r.reported + r.held.size() != r.optimizer->progress().evaluations) {
        throw std::invalid_argument("saved state: runs[" + std::to_string(i) +
                                    "]: reported and held commits do not add up to the run's");
      }
      restored.push_back(std::move(r));
    }
    run_ = std::move(restored);
    unasked_held_ = unasked;
    reported_ = saved::integer<std::size_t>(j, "reported");
    turn_ = saved::integer<std::size_t>(j, "turn");
    best_run_ = saved::integer<std::size_t>(j, "best_run");
    if (turn_ >= runs_ || best_run_ >= runs_) throw std::invalid_argument("saved state: turn or best_run out of range");
    have_best_ = j.at("have_best").get<bool>();
    best_value_ = value_from_json(j.at("best_value"), "best_value");
    if (have_best_ && !std::isfinite(best_value_)) best_value_ = worst();
    best_x_ = j.at("best_x").get<std::vector<double>>();
    next_id_ = saved::integer<std::uint64_t>(j, "next_id");
    asked_count_ = saved::integer<std::size_t>(j, "asked");
    asked_.clear();
    resolved_.clear();
  }

 private:
  struct Asked {
    std::size_t run = 0;
    std::uint64_t inner_id = 0;
    std::vector<double> x;
    bool replay = false;  // a held commit asked again after a restore
    bool told = false;
    double value = 0.0;
  };
  struct Held {
    std::uint64_t outer_id = 0;  // 0: restored, not asked again yet
    std::vector<double> x;
    double value = 0.0;
    bool told = false;
  };
  struct Run {
    explicit Run(std::unique_ptr<Optimizer> o)
        : optimizer(std::move(o)), reports_resolutions(optimizer->take_resolved().has_value()),
          last(optimizer->progress()) {}
    std::unique_ptr<Optimizer> optimizer;
    // DHC reports what it committed (take_resolved) and orders out-of-order tells itself;
    // the others commit each tell at once, so the wrapper tells them in ask order.
    bool reports_resolutions;
    std::deque<std::uint64_t> ask_order;  // for those: asked, not yet told to the run
    std::unordered_map<std::uint64_t, std::uint64_t> outer_of;  // the run's id -> ours
    std::deque<Held> held;       // committed by the run, not yet reported, in its commit order
    std::size_t reported = 0;    // commits reported
    std::size_t outstanding = 0; // asked, not yet reported or discarded
    bool exhausted = false;      // asked nothing last time; asked again after a tell
    // The run's progress as of its last ask, tell or restore (progress() is asked after every
    // tell, and asking each of K runs each time was O(K) inner calls per evaluation).
    OptimizerProgress last;
  };

  // A run is out of the interleaving once it has ended and everything it committed is
  // reported. Whether it has ended after n commits depends only on those commits, so this
  // is the same in every run of the same settings.
  bool finished(std::size_t i) const {
    const Run& r = run_[i];
    return r.held.empty() && r.optimizer->done() &&
           r.reported == r.last.evaluations;
  }

  bool better(double a, double b) const {
    if (!std::isfinite(a)) return false;
    if (!std::isfinite(b)) return true;
    return settings_.goal == Goal::minimize ? a < b : a > b;
  }

  // Reports held commits in the fixed interleaving, as far as the turns allow.
  void release() {
    for (;;) {
      std::size_t skipped = 0;
      while (skipped < runs_ && finished(turn_)) {
        turn_ = (turn_ + 1) % runs_;
        ++skipped;
      }
      if (skipped == runs_) return;
      Run& r = run_[turn_];
      if (r.held.empty() || !r.held.front().told) return;  // its turn, not committed yet
      Held h = std::move(r.held.front());
      r.held.pop_front();
      ++r.reported;
      --r.outstanding;
      ++reported_;
      if (!have_best_ || better(h.value, best_value_)) {
        if (std::isfinite(h.value) || !have_best_) {
          best_value_ = std::isfinite(h.value) ? h.value : worst();
          best_x_ = h.x;
          best_run_ = turn_;
          have_best_ = true;
        }
      }
      resolved_.push_back(Resolution{h.outer_id, true, reported_, best_value_});
      asked_.erase(h.outer_id);
      turn_ = (turn_ + 1) % runs_;
    }
  }

  double worst() const {
    return settings_.goal == Goal::minimize ? std::numeric_limits<double>::infinity()
                                            : -std::numeric_limits<double>::infinity();
  }

  std::string name_;
  OptimizerFactory make_;
  OptimizerSettings settings_;
  std::size_t runs_;
  std::vector<Run> run_;
  std::unordered_map<std::uint64_t, Asked> asked_;
  std::vector<Resolution> resolved_;
  std::size_t reported_ = 0;
  std::size_t turn_ = 0;
  std::size_t ask_cursor_ = 0;
  // ask(): the runs that may ask, in the order they may (kept to reuse its storage).
  std::vector<std::pair<std::size_t, std::size_t>> order_;
  std::size_t asked_count_ = 0;
  std::size_t unasked_held_ = 0;  // restored held commits not asked again yet (Held::outer_id 0)
  std::uint64_t next_id_ = 1;
  std::vector<double> best_x_;
  double best_value_ = 0.0;
  std::size_t best_run_ = 0;
  bool have_best_ = false;
};

}  // namespace

OptimizerSettings independent_run_settings(const OptimizerSettings& settings, std::size_t runs,
                                           std::size_t index) {
  OptimizerSettings s = settings;
  s.budget = settings.budget / runs + (index < settings.budget % runs ? 1 : 0);
  if (index > 0) {
    // Not seed + index: the paper's runs at once use seeds S, S+1, ... (main-job.sh --runs),
    // whose runs would then share climbs.
    std::uint64_t mix = settings.seed ^ (0xA5A5A5A5A5A5A5A5ULL * index);
    s.seed = splitmix64(mix);
    s.start.clear();
  }
  return s;
}

std::unique_ptr<Optimizer> make_independent_runs(const std::string& name, std::size_t runs,
                                                 OptimizerFactory make,
                                                 const OptimizerSettings& settings) {
  if (runs < 2 || runs > kMaxIndependentRuns) {
    throw std::invalid_argument(name + ": parameter 'independent_runs' must be an integer in [1, " +
                                std::to_string(kMaxIndependentRuns) + "], got " + std::to_string(runs));
  }
  if (runs > settings.budget) {
    throw std::invalid_argument(name + ": parameter 'independent_runs' (" + std::to_string(runs) +
                                ") is larger than the budget (" + std::to_string(settings.budget) +
                                "): every run needs one evaluation at least");
  }
  if (settings.target) {
    throw std::invalid_argument(
        name + ": parameter 'independent_runs' cannot be combined with a target: which run "
               "reaches it first, and what the others committed by then, would depend on timing");
  }
  return std::make_unique<IndependentRuns>(name, runs, std::move(make), settings);
}

}  // namespace imp::learn
