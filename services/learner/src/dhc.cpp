#include "imp/learner/dhc.hpp"
#include "imp/learner/saved_state.hpp"

#include "imp/common/random.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <stdexcept>

namespace imp::learn {
namespace {

using Vec = std::vector<double>;
constexpr double kInf = std::numeric_limits<double>::infinity();

double norm(const Vec& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

double distance(const Vec& a, const Vec& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

// JSON has no infinity: costs are written as numbers or "inf".
nlohmann::json cost_to_json(double c) { return std::isinf(c) ? nlohmann::json("inf") : nlohmann::json(c); }
double cost_from_json(const nlohmann::json& j) { return j.is_string() ? kInf : j.get<double>(); }

// The defaults are the rule measured in docs/optimizer-benchmarks.md ("DHC's defaults"):
// uniform restarts, climbs that end at steps of 1e-5 of the box, and the opposite of a
// successful vector kept at no less than a quarter of it. Yuret's literal rules
// ({"restart": "diverse", "min_step": 1e-7, "opposite": "halve"}) fit the paper's 1-5-1
// network on 7 of 20 seeds of the bench within 20000 evaluations; these on 14 of 20.
struct Params {
  double initial_step = 0.25;
  double min_step = 1e-5;
  bool uniform_restart = true;
  std::size_t restart_candidates = 20;
  double min_restart_step = 0.01;
  bool diagonal = true;
  // "halve": a success halves the opposite vector (Yuret). Repeated successes then shrink it
  // geometrically, below min_step while its partner still overshoots, and the climb ends
  // short of the optimum (the 10-D sphere stopped at f = 2.7e-3 with a first step of 0.05).
  // "relative" (default): it is halved, but kept at a quarter of the successful vector's length
  // at least, so the way back stays on the scale the climb works at.
  bool halve_opposite = false;
};

Params parse_params(const nlohmann::json& p) {
  if (!p.is_object()) throw std::invalid_argument("dhc: parameters must be an object");
  Params out;
  for (const auto& item : p.items()) {
    const std::string& k = item.key();
    const auto& v = item.value();
    auto positive = [&](double lo, double hi) {
      if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi)) {
        throw std::invalid_argument("dhc: parameter '" + k + "' must be a number in [" +
                                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
      }
      return v.get<double>();
    };
    if (k == "initial_step") {
      out.initial_step = positive(1e-12, 1.0);
    } else if (k == "min_step") {
      out.min_step = positive(1e-15, 1.0);
    } else if (k == "min_restart_step") {
      out.min_restart_step = positive(1e-12, 1.0);
    } else if (k == "restart_candidates") {
      out.restart_candidates = static_cast<std::size_t>(positive(1, 1e6));
    } else if (k == "restart") {
      if (v != "diverse" && v != "uniform") {
        throw std::invalid_argument("dhc: parameter 'restart' must be \"diverse\" or \"uniform\"");
      }
      out.uniform_restart = v == "uniform";
    } else if (k == "diagonal") {
      if (!v.is_boolean()) throw std::invalid_argument("dhc: parameter 'diagonal' must be a bool");
      out.diagonal = v.get<bool>();
    } else if (k == "opposite") {
      if (v != "relative" && v != "halve") {
        throw std::invalid_argument("dhc: parameter 'opposite' must be \"relative\" or \"halve\"");
      }
      out.halve_opposite = v == "halve";
    } else {
      throw std::invalid_argument("dhc: unknown parameter '" + k +
                                  "' (expected initial_step, min_step, restart, "
                                  "restart_candidates, min_restart_step, diagonal, opposite)");
    }
  }
  return out;
}

// What the algorithm wants evaluated next.
struct Proposal {
  enum Kind { start, step } kind = start;
  int vector = -1;  // index of the step vector (kind == step)
  Vec u;            // the point, box-normalised
  bool operator==(const Proposal& o) const {
    return kind == o.kind && vector == o.vector && u == o.u;
  }
};

// The sequential algorithm's whole state. Copyable: speculation runs on a copy.
struct State {
  enum Phase { need_start, awaiting_start, searching } phase = need_start;
  Vec x;              // current point (u)
  double fx = kInf;   // its cost (lower is better)
  std::vector<Vec> vectors;  // 2n axis vectors (+e_i at 2i, -e_i at 2i+1), then the diagonal pair
  int last_success = -1;
  Vec start_u;               // the climb's start point while awaiting its value
  std::vector<Vec> optima;   // ends of finished climbs
  std::vector<double> optima_cost;
  Vec best_u;
  double best_cost = kInf;
  bool have_best = false;
  Xoshiro256::State rng{};
  std::size_t evaluations = 0;
  std::size_t restarts = 0;  // climbs started after the first
};

class Dhc final : public Optimizer {
 public:
  explicit Dhc(const OptimizerSettings& s) : settings_(s), params_(parse_params(s.parameters)) {
    const std::size_t n = s.lower.size();
    if (n == 0 || s.upper.size() != n) {
      throw std::invalid_argument("dhc: lower and upper must have the same, non-zero size");
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!(std::isfinite(s.lower[i]) && std::isfinite(s.upper[i]) && s.lower[i] < s.upper[i])) {
        throw std::invalid_argument("dhc: bounds of variable " + std::to_string(i) +
                                    ": expected finite lower < upper, got [" +
                                    std::to_string(s.lower[i]) + ", " + std::to_string(s.upper[i]) +
                                    "]");
      }
    }
    if (s.target && !std::isfinite(*s.target)) {
      throw std::invalid_argument("dhc: expected a finite target");
    }
    if (!s.start.empty()) {
      if (s.start.size() != n) throw std::invalid_argument("dhc: start has the wrong size");
      for (std::size_t i = 0; i < n; ++i) {
        if (!(s.start[i] >= s.lower[i] && s.start[i] <= s.upper[i])) {
          throw std::invalid_argument("dhc: start[" + std::to_string(i) + "] outside the bounds");
        }
      }
    }
    committed_.rng = Xoshiro256(s.seed).state();
  }

  std::string name() const override { return "dhc"; }

  std::optional<Candidate> ask() override {
    if (done()) return std::nullopt;
    if (!issued_.empty() && issued_.back().proposal.kind == Proposal::start) return std::nullopt;
    if (committed_.evaluations + issued_.size() >= settings_.budget) return std::nullopt;
    if (issued_.empty()) {
      speculative_ = committed_;
      ++chain_;  // every ask until the next commit is measured against committed_.fx
    }
    Proposal p = propose(speculative_);
    if (p.kind == Proposal::step) fail(speculative_, p);  // assume it fails, for the next ask
    const std::uint64_t id = next_id_++;
    issued_.push_back({id, p});
    ++asked_;
    // A later ask of this chain is moot once one before it beats the current point: that
    // success moves the point and discards it (commit()).
    Speculation chain{chain_, from_cost(committed_.fx), settings_.goal != Goal::minimize};
    return Candidate{id, to_real(p.u), chain};
  }

  void tell(std::uint64_t id, double value) override {
    const bool pending = std::any_of(issued_.begin(), issued_.end(),
                                     [&](const Issued& i) { return i.id == id; });
    if (!pending) {
      // Already committed, or a speculation that a success made unnecessary: ignored.
      if (id < next_id_) return;
      throw std::invalid_argument("dhc: tell for candidate " + std::to_string(id) +
                                  ", which was never asked");
    }
    results_[id] = value;
    while (!issued_.empty() && results_.count(issued_.front().id)) {
      const Issued front = issued_.front();
      issued_.pop_front();
      const double v = results_[front.id];
      results_.erase(front.id);
      resolved_.push_back({front.id, true});
      commit(front.proposal, v);
    }
  }

  std::optional<std::vector<Resolution>> take_resolved() override {
    std::vector<Resolution> out;
    out.swap(resolved_);
    return out;
  }

  bool done() const override {
    if (committed_.evaluations >= settings_.budget) return true;
    return settings_.target && committed_.have_best && reached(committed_.best_cost);
  }

  OptimizerProgress progress() const override {
    OptimizerProgress p;
    p.evaluations = committed_.evaluations;
    p.evaluations_asked = asked_;
    p.best_value = from_cost(committed_.best_cost);
    p.current_value = from_cost(committed_.fx);
    for (const Vec& v : committed_.vectors) p.step_size = std::max(p.step_size, norm(v));
    p.restarts = committed_.restarts;
    return p;
  }

  std::vector<double> best_x() const override {
    return committed_.have_best ? to_real(committed_.best_u) : std::vector<double>{};
  }
  double best_value() const override { return from_cost(committed_.best_cost); }

  nlohmann::json save() const override {
    const State& s = committed_;
    nlohmann::json optima_cost = nlohmann::json::array();
    for (double c : s.optima_cost) optima_cost.push_back(cost_to_json(c));
    return {{"algorithm", "dhc"},
            {"dimension", settings_.lower.size()},
            {"phase", static_cast<int>(s.phase)},
            {"x", s.x},
            {"fx", cost_to_json(s.fx)},
            {"vectors", s.vectors},
            {"last_success", s.last_success},
            {"start_u", s.start_u},
            {"optima", s.optima},
            {"optima_cost", optima_cost},
            {"best_u", s.best_u},
            {"best_cost", cost_to_json(s.best_cost)},
            {"have_best", s.have_best},
            {"rng", s.rng},
            {"evaluations", s.evaluations},
            {"restarts", s.restarts},
            {"next_id", next_id_},
            {"asked", asked_}};
  }

  void restore(const nlohmann::json& j) override {
    if (j.value("algorithm", "") != "dhc" ||
        saved::integer_or<std::size_t>(j, "dimension", 0) != settings_.lower.size()) {
      throw std::invalid_argument("dhc: the saved state is not a DHC state of this dimension");
    }
    State s;
    const int phase = saved::integer<int>(j, "phase");
    if (phase < State::need_start || phase > State::searching) {
      throw std::invalid_argument("dhc: saved state: phase " + std::to_string(phase) +
                                  " is not one of 0, 1, 2");
    }
    s.phase = static_cast<State::Phase>(phase);
    s.x = j.at("x").get<Vec>();
    s.fx = cost_from_json(j.at("fx"));
    s.vectors = j.at("vectors").get<std::vector<Vec>>();
    s.last_success = saved::integer<int>(j, "last_success");
    s.start_u = j.at("start_u").get<Vec>();
    s.optima = j.at("optima").get<std::vector<Vec>>();
    for (const auto& c : j.at("optima_cost")) s.optima_cost.push_back(cost_from_json(c));
    s.best_u = j.at("best_u").get<Vec>();
    s.best_cost = cost_from_json(j.at("best_cost"));
    s.have_best = j.at("have_best").get<bool>();
    s.rng = saved::rng(j);
    s.evaluations = saved::integer<std::size_t>(j, "evaluations");
    s.restarts = saved::integer<std::size_t>(j, "restarts");
    check_restored(s);
    committed_ = s;
    next_id_ = saved::integer<std::uint64_t>(j, "next_id");
    asked_ = saved::integer<std::size_t>(j, "asked");
    if (asked_ < s.evaluations) {
      throw std::invalid_argument("dhc: saved state: asked " + std::to_string(asked_) +
                                  " is below evaluations " + std::to_string(s.evaluations));
    }
    issued_.clear();
    results_.clear();
    resolved_.clear();
  }

 private:
  // A saved state is outside input (a checkpoint file): every size and index is checked
  // against the problem before the algorithm indexes with it (an empty x with last_success
  // 1e6 crashed the climb).
  void check_restored(const State& s) const {
    const std::size_t n = settings_.lower.size();
    const auto fail = [](const std::string& what) {
      throw std::invalid_argument("dhc: saved state: " + what);
    };
    const auto point = [&](const Vec& v, const char* name, bool may_be_empty) {
      if (v.empty() && may_be_empty) return;
      if (v.size() != n) {
        fail(std::string(name) + " has " + std::to_string(v.size()) + " coordinates, expected " +
             std::to_string(n));
      }
    };
    point(s.x, "x", s.phase != State::searching);
    point(s.start_u, "start_u", s.phase != State::awaiting_start);
    point(s.best_u, "best_u", !s.have_best);
    if (s.vectors.size() > 2 * n + 2) fail("more than 2n + 2 search vectors");
    if (s.phase == State::searching && s.vectors.size() < 2 * n) fail("fewer than 2n search vectors");
    for (const Vec& v : s.vectors) point(v, "a search vector", false);
    if (s.last_success < -1 || s.last_success >= static_cast<int>(s.vectors.size())) {
      fail("last_success " + std::to_string(s.last_success) + " is not -1 or a vector index");
    }
    for (const Vec& v : s.optima) point(v, "an optimum", false);
    if (s.optima_cost.size() != s.optima.size()) fail("optima and optima_cost differ in length");
    if (s.evaluations > settings_.budget) {
      fail("evaluations " + std::to_string(s.evaluations) + " exceed the budget " +
           std::to_string(settings_.budget));
    }
    if (s.restarts > s.evaluations) fail("more restarts than evaluations");
  }

  struct Issued {
    std::uint64_t id;
    Proposal proposal;
  };

  double to_cost(double value) const {
    if (!std::isfinite(value)) return kInf;
    return settings_.goal == Goal::minimize ? value : -value;
  }
  double from_cost(double cost) const {
    return settings_.goal == Goal::minimize ? cost : -cost;
  }
  bool reached(double cost) const { return cost <= to_cost(*settings_.target); }

  Vec to_real(const Vec& u) const {
    Vec x(u.size());
    for (std::size_t i = 0; i < u.size(); ++i) {
      const double lo = settings_.lower[i], hi = settings_.upper[i];
      x[i] = std::clamp(lo + u[i] * (hi - lo), lo, hi);  // rounding must not leave the box
    }
    return x;
  }
  Vec to_unit(const Vec& x) const {
    Vec u(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      u[i] = (x[i] - settings_.lower[i]) / (settings_.upper[i] - settings_.lower[i]);
    }
    return u;
  }

  // Starts a climb: where, and with which step. Consumes random numbers.
  void begin_climb(State& s) const {
    const std::size_t n = settings_.lower.size();
    Xoshiro256 rng(s.rng);
    auto random_point = [&] {
      Vec u(n);
      for (double& v : u) v = rng.uniform();
      return u;
    };
    double step = params_.initial_step;
    const bool first = s.optima.empty() && s.evaluations == 0;
    if (first && !settings_.start.empty()) {
      s.start_u = to_unit(settings_.start);
    } else if (first || params_.uniform_restart || s.optima.empty()) {
      s.start_u = random_point();
    } else {
      // Diversity: the candidate farthest from its nearest known optimum.
      double best_distance = -1.0;
      for (std::size_t c = 0; c < params_.restart_candidates; ++c) {
        Vec u = random_point();
        double nearest = kInf;
        for (const Vec& o : s.optima) nearest = std::min(nearest, distance(u, o));
        if (nearest > best_distance) {
          best_distance = nearest;
          s.start_u = u;
        }
      }
      step = std::min(0.5, std::max(0.5 * best_distance, params_.min_restart_step));
    }
    s.rng = rng.state();
    s.vectors.assign(2 * n, Vec(n, 0.0));
    for (std::size_t i = 0; i < n; ++i) {
      s.vectors[2 * i][i] = step;
      s.vectors[2 * i + 1][i] = -step;
    }
    s.last_success = -1;
    s.phase = State::awaiting_start;
  }

  // The next point the sequential algorithm evaluates; advances the state through every
  // decision that needs no evaluation (end of a climb, steps blocked by the bounds).
  Proposal propose(State& s) const {
    for (;;) {
      if (s.phase == State::need_start) {
        begin_climb(s);
        return Proposal{Proposal::start, -1, s.start_u};
      }
      if (s.phase == State::awaiting_start) {
        throw std::logic_error("dhc: a climb's start was proposed twice");
      }
      int largest = 0;
      double largest_norm = -1.0;
      for (std::size_t i = 0; i < s.vectors.size(); ++i) {
        const double l = norm(s.vectors[i]);
        if (l > largest_norm) {  // ties: the lowest index, so the order is defined
          largest_norm = l;
          largest = static_cast<int>(i);
        }
      }
      if (largest_norm < params_.min_step) {  // local optimum: the climb ends
        s.optima.push_back(s.x);
        s.optima_cost.push_back(s.fx);
        ++s.restarts;
        s.phase = State::need_start;
        continue;
      }
      Vec u = s.x;
      const Vec& v = s.vectors[largest];
      for (std::size_t i = 0; i < u.size(); ++i) u[i] = std::clamp(u[i] + v[i], 0.0, 1.0);
      if (u == s.x) {  // the box blocks this direction entirely
        for (double& c : s.vectors[largest]) c *= 0.5;
        continue;
      }
      return Proposal{Proposal::step, largest, u};
    }
  }

  static int opposite(int i, std::size_t axis_vectors) {
    if (static_cast<std::size_t>(i) < axis_vectors) return i ^ 1;  // 2k <-> 2k+1
    return static_cast<int>(axis_vectors) + ((i - static_cast<int>(axis_vectors)) ^ 1);
  }

  void shrink_opposite(Vec& back, double success_length) const {
    const double length = norm(back);
    if (length == 0.0) return;
    const double shrunk = params_.halve_opposite ? 0.5 * length
                                                 : std::max(0.5 * length, 0.25 * success_length);
    for (double& c : back) c *= shrunk / length;
  }

  static void fail(State& s, const Proposal& p) {
    for (double& c : s.vectors[p.vector]) c *= 0.5;
  }

  static void note_best(State& s, const Vec& u, double cost) {
    if (!s.have_best || cost < s.best_cost) {
      s.best_cost = cost;
      s.best_u = u;
      s.have_best = true;
    }
  }

  // Applies an evaluated proposal; true when it moved the search point.
  bool apply(State& s, const Proposal& p, double cost) const {
    if (p.kind == Proposal::start) {
      s.x = p.u;
      s.fx = cost;
      s.phase = State::searching;
      note_best(s, p.u, cost);
      return true;
    }
    if (!(cost < s.fx)) {
      fail(s, p);
      return false;
    }
    s.x = p.u;
    s.fx = cost;
    note_best(s, p.u, cost);
    const std::size_t axis = 2 * settings_.lower.size();
    const int i = p.vector;
    Vec diagonal;
    // A diagonal forms when an axis vector succeeds after a different vector did. A success of
    // the diagonal itself keeps it (and doubles it when repeated): re-forming it there would
    // add the last axis step again on every diagonal success, and the climb would stall in
    // curved valleys (measured: Rosenbrock unsolved in 9 of 10 seeds within 1e5 evaluations).
    const bool make_diagonal = params_.diagonal && s.last_success >= 0 && s.last_success != i &&
                               i < static_cast<int>(axis);
    if (make_diagonal) {
      diagonal = s.vectors[s.last_success];
      for (std::size_t k = 0; k < diagonal.size(); ++k) diagonal[k] += s.vectors[i][k];
    }
    if (s.last_success == i) {
      for (double& c : s.vectors[i]) c *= 2.0;
    }
    shrink_opposite(s.vectors[opposite(i, axis)], norm(s.vectors[i]));  // don't walk straight back
    s.last_success = i;
    if (make_diagonal) {
      Vec negative = diagonal;
      for (double& c : negative) c = -c;
      s.vectors.resize(axis);
      s.vectors.push_back(diagonal);
      s.vectors.push_back(negative);
    }
    return true;
  }

  void commit(const Proposal& issued, double value) {
    const Proposal p = propose(committed_);
    if (!(p == issued)) throw std::logic_error("dhc: speculation diverged from the sequential run");
    const bool moved = apply(committed_, p, to_cost(value));
    ++committed_.evaluations;
    if (moved) {
      // Everything speculated after this point assumed it would fail.
      for (const Issued& i : issued_) {
        results_.erase(i.id);
        resolved_.push_back({i.id, false});
      }
      issued_.clear();
    }
  }

  OptimizerSettings settings_;
  Params params_;
  State committed_;
  State speculative_;
  std::deque<Issued> issued_;
  std::map<std::uint64_t, double> results_;
  std::vector<Resolution> resolved_;  // since the last take_resolved(); not saved (transient)
  std::uint64_t next_id_ = 1;
  std::size_t asked_ = 0;
  std::uint64_t chain_ = 0;  // speculation chains so far (transient, like resolved_)
};

}  // namespace

std::unique_ptr<Optimizer> make_dhc(const OptimizerSettings& settings) {
  return std::make_unique<Dhc>(settings);
}

}  // namespace imp::learn
