// NLopt behind ask/tell (see nlopt_optimizer.hpp).
//
// Threads. nlopt_optimize() runs on a worker thread owned by the optimizer. Its objective
// posts the point as the pending candidate and blocks on a condition variable until tell()
// gives the value back (or the optimizer is destroyed / restored, which makes the objective
// call nlopt_force_stop and return). tell() waits until the worker has either posted the
// next candidate or finished, so after every public call the state is settled and the
// sequence of candidates does not depend on thread timing.
//
// Randomness. CRS2_LM draws from NLopt's own Mersenne Twister. In Debian's libnlopt 2.7.1
// that generator is thread-local (libnlopt.so.0 has a 2.5 kB TLS segment: the MT19937
// state), so the worker calls nlopt_srand(seed) on its own thread before creating the
// optimizer, and several runs alive in one process (even interleaved) stay independent and
// deterministic; the test InterleavedCrs2RunsMatchSeparateRuns checks this. With an NLopt
// built without thread-local storage the generator would be one global stream and
// concurrent runs would not be reproducible. g_nlopt_setup serialises seeding and creation;
// it is deliberately not held for a whole run, which would deadlock a caller that drives two
// optimizers alternately from one thread.
//
// Save/restore. NLopt's state cannot be serialised, so save() writes the committed
// evaluations and restore() starts a fresh NLopt run that is fed those values back (checking
// that every replayed point equals the recorded one bit for bit), then continues live.
#include "imp/learner/nlopt_optimizer.hpp"

#include "imp/common/random.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

namespace imp::learn {
namespace {

std::mutex g_nlopt_setup;

struct AlgorithmInfo {
  const char* name;
  nlopt_algorithm id;
};
constexpr AlgorithmInfo kAlgorithms[] = {
    {"bobyqa", NLOPT_LN_BOBYQA},
    {"crs2_lm", NLOPT_GN_CRS2_LM},
    {"neldermead", NLOPT_LN_NELDERMEAD},
    {"sbplx", NLOPT_LN_SBPLX},
};

nlopt_algorithm lookup_algorithm(const std::string& name) {
  for (const auto& a : kAlgorithms) {
    if (name == a.name) return a.id;
  }
  throw std::invalid_argument("nlopt optimizer: expected algorithm bobyqa, crs2_lm, "
                              "neldermead or sbplx, got \"" + name + "\"");
}

bool same_bits(const std::vector<double>& a, const double* b) {
  return std::memcmp(a.data(), b, a.size() * sizeof(double)) == 0;
}

struct Evaluation {
  std::vector<double> x;
  double value;  ///< as told (goal's scale); non-finite already replaced by the worst value
};

class NloptOptimizer final : public Optimizer {
 public:
  NloptOptimizer(std::string algorithm, nlopt_algorithm id, OptimizerSettings settings,
                 double initial_step, std::vector<double> start)
      : algorithm_(std::move(algorithm)),
        id_(id),
        settings_(std::move(settings)),
        initial_step_(initial_step),
        start_(std::move(start)) {
    reset_state();
  }

  ~NloptOptimizer() override { stop_worker(); }

  NloptOptimizer(const NloptOptimizer&) = delete;
  NloptOptimizer& operator=(const NloptOptimizer&) = delete;

  std::string name() const override { return algorithm_; }

  std::optional<Candidate> ask() override {
    std::unique_lock<std::mutex> lock(mutex_);
    if (finished_locked()) return std::nullopt;
    start_worker_locked(lock);
    settle(lock);
    if (state_ != State::waiting || handed_out_) return std::nullopt;
    handed_out_ = true;
    return pending_;
  }

  void tell(std::uint64_t id, double value) override {
    std::unique_lock<std::mutex> lock(mutex_);
    if (id == 0 || id > last_id_) {
      throw std::invalid_argument("nlopt optimizer: tell for candidate " + std::to_string(id) +
                                  ", which was never asked (last id " +
                                  std::to_string(last_id_) + ")");
    }
    if (state_ != State::waiting || !handed_out_ || pending_.id != id) return;  // stale
    told_ = std::isfinite(value) ? value : worst();
    state_ = State::running;
    cv_.notify_all();
    settle(lock);
  }

  bool done() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return finished_locked();
  }

  OptimizerProgress progress() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    OptimizerProgress p;
    p.evaluations = committed_.size();
    p.evaluations_asked = committed_.size() + (state_ == State::waiting && handed_out_ ? 1 : 0);
    p.best_value = best_value_;
    p.current_value = committed_.empty() ? best_value_ : committed_.back().value;
    p.step_size = 0.0;  // NLopt does not expose its trust region / simplex size
    p.restarts = 0;
    return p;
  }

  std::vector<double> best_x() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return best_x_;
  }

  double best_value() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return best_value_;
  }

  nlohmann::json save() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    nlohmann::json evals = nlohmann::json::array();
    for (const auto& e : committed_) {
      nlohmann::json value = e.value;
      if (!std::isfinite(e.value)) value = nullptr;  // JSON has no infinity: null = worst
      evals.push_back({{"x", e.x}, {"value", value}});
    }
    return {{"algorithm", algorithm_},
            {"dimension", settings_.lower.size()},
            {"seed", settings_.seed},
            {"evaluations", std::move(evals)}};
  }

  void restore(const nlohmann::json& state) override {
    std::vector<Evaluation> replay = parse_state(state);
    stop_worker();
    std::unique_lock<std::mutex> lock(mutex_);
    reset_state();
    replay_ = std::move(replay);
    if (replay_.size() > settings_.budget) {
      throw std::invalid_argument("nlopt optimizer: saved state has " +
                                  std::to_string(replay_.size()) +
                                  " evaluations, more than the budget " +
                                  std::to_string(settings_.budget));
    }
    if (replay_.empty()) return;
    start_worker_locked(lock);
    settle(lock);
    if (!error_.empty()) throw std::runtime_error(error_);
    if (committed_.size() < replay_.size()) {
      throw std::runtime_error("nlopt optimizer: restore: NLopt finished after " +
                               std::to_string(committed_.size()) + " of " +
                               std::to_string(replay_.size()) + " saved evaluations");
    }
  }

 private:
  enum class State { idle, running, waiting, finished };

  double worst() const {
    return settings_.goal == Goal::minimize ? std::numeric_limits<double>::infinity()
                                            : -std::numeric_limits<double>::infinity();
  }
  double cost(double value) const { return settings_.goal == Goal::minimize ? value : -value; }
  bool better(double a, double b) const {
    return settings_.goal == Goal::minimize ? a < b : a > b;
  }
  bool target_reached_locked() const {
    if (!settings_.target || committed_.empty()) return false;
    return settings_.goal == Goal::minimize ? best_value_ <= *settings_.target
                                            : best_value_ >= *settings_.target;
  }
  bool finished_locked() const {
    return state_ == State::finished || committed_.size() >= settings_.budget ||
           target_reached_locked();
  }

  void reset_state() {
    state_ = State::idle;
    committed_.clear();
    replay_.clear();
    pending_ = Candidate{};
    handed_out_ = false;
    last_id_ = 0;
    told_ = 0.0;
    stop_requested_ = false;
    error_.clear();
    best_x_ = start_;
    best_value_ = worst();
  }

  std::vector<Evaluation> parse_state(const nlohmann::json& state) const {
    const auto where = [](const std::string& what) {
      return std::invalid_argument("nlopt optimizer: restore: " + what);
    };
    if (!state.is_object()) throw where("expected an object");
    if (state.value("algorithm", std::string()) != algorithm_) {
      throw where("expected algorithm \"" + algorithm_ + "\", got " +
                  (state.contains("algorithm") ? state["algorithm"].dump() : "none"));
    }
    const std::size_t n = settings_.lower.size();
    if (!state.contains("evaluations") || !state["evaluations"].is_array()) {
      throw where("expected an array \"evaluations\"");
    }
    std::vector<Evaluation> out;
    for (const auto& e : state["evaluations"]) {
      if (!e.is_object() || !e.contains("x") || !e["x"].is_array() || e["x"].size() != n) {
        throw where("expected evaluations of {\"x\": [" + std::to_string(n) +
                    " numbers], \"value\": number|null}, got " + e.dump());
      }
      Evaluation ev;
      for (const auto& xi : e["x"]) {
        if (!xi.is_number()) throw where("expected a number in x, got " + xi.dump());
        ev.x.push_back(xi.get<double>());
      }
      const auto& v = e.contains("value") ? e["value"] : nlohmann::json();
      if (v.is_null()) {
        ev.value = worst();
      } else if (v.is_number()) {
        ev.value = v.get<double>();
      } else {
        throw where("expected a number or null as value, got " + v.dump());
      }
      out.push_back(std::move(ev));
    }
    return out;
  }

  void start_worker_locked(std::unique_lock<std::mutex>& /*lock*/) {
    if (state_ != State::idle) return;
    if (settings_.budget == 0) {  // nlopt maxeval 0 would mean "no limit"
      state_ = State::finished;
      return;
    }
    state_ = State::running;
    worker_ = std::thread([this] { run_worker(); });
  }

  /// Waits until the worker has posted a candidate or finished.
  void settle(std::unique_lock<std::mutex>& lock) {
    cv_.wait(lock, [this] { return state_ == State::waiting || state_ == State::finished ||
                                   state_ == State::idle; });
  }

  void stop_worker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_requested_ = true;
      cv_.notify_all();
    }
    if (worker_.joinable()) worker_.join();
  }

  void run_worker() {
    const unsigned n = static_cast<unsigned>(settings_.lower.size());
    nlopt_opt opt = nullptr;
    {
      std::lock_guard<std::mutex> setup(g_nlopt_setup);
      nlopt_srand(static_cast<unsigned long>(settings_.seed));  // this thread's generator
      opt = nlopt_create(id_, n);
    }
    nlopt_result result = NLOPT_FAILURE;
    std::vector<double> x = start_;
    if (opt != nullptr) {
      std::vector<double> step(n);
      for (unsigned i = 0; i < n; ++i) {
        step[i] = initial_step_ * (settings_.upper[i] - settings_.lower[i]);
      }
      nlopt_set_lower_bounds(opt, settings_.lower.data());
      nlopt_set_upper_bounds(opt, settings_.upper.data());
      nlopt_set_min_objective(opt, &NloptOptimizer::objective, this);
      nlopt_set_maxeval(opt, static_cast<int>(std::min<std::size_t>(
                                 settings_.budget, std::numeric_limits<int>::max())));
      if (settings_.target) nlopt_set_stopval(opt, cost(*settings_.target));
      nlopt_set_initial_step(opt, step.data());
      opt_ = opt;
      double f = 0.0;
      result = nlopt_optimize(opt, x.data(), &f);
      nlopt_destroy(opt);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    opt_ = nullptr;
    result_ = result;
    if (opt == nullptr) error_ = "nlopt optimizer: nlopt_create failed for " + algorithm_;
    state_ = State::finished;
    cv_.notify_all();
  }

  static double objective(unsigned n, const double* x, double* /*grad*/, void* data) {
    auto* self = static_cast<NloptOptimizer*>(data);
    return self->evaluate(n, x);
  }

  double evaluate(unsigned n, const double* x_nlopt) {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto stop = [&] {
      nlopt_force_stop(opt_);
      return std::numeric_limits<double>::infinity();
    };
    if (stop_requested_ || !error_.empty() || finished_locked()) return stop();
    // NLopt keeps its points inside the bounds; clamp anyway so the contract holds exactly.
    std::vector<double> x(x_nlopt, x_nlopt + n);
    for (unsigned i = 0; i < n; ++i) x[i] = std::clamp(x[i], settings_.lower[i], settings_.upper[i]);
    const std::size_t k = committed_.size();
    double value = 0.0;
    if (k < replay_.size()) {
      if (!same_bits(replay_[k].x, x.data())) {
        error_ = "nlopt optimizer: restore: evaluation " + std::to_string(k + 1) +
                 " asks a different point than the saved run (different settings, seed or "
                 "NLopt version?)";
        return stop();
      }
      value = replay_[k].value;
    } else {
      pending_ = Candidate{k + 1, x};
      last_id_ = k + 1;
      handed_out_ = false;
      state_ = State::waiting;
      cv_.notify_all();
      cv_.wait(lock, [this] { return state_ == State::running || stop_requested_; });
      if (stop_requested_) return stop();
      value = told_;
    }
    commit(std::move(x), value);
    if (finished_locked()) nlopt_force_stop(opt_);
    return std::isfinite(value) ? cost(value) : std::numeric_limits<double>::infinity();
  }

  void commit(std::vector<double> x, double value) {
    if (committed_.empty() || better(value, best_value_)) {
      best_value_ = value;
      best_x_ = x;
    }
    committed_.push_back({std::move(x), value});
  }

  const std::string algorithm_;
  const nlopt_algorithm id_;
  const OptimizerSettings settings_;
  const double initial_step_;
  const std::vector<double> start_;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::thread worker_;
  nlopt_opt opt_ = nullptr;  // owned by the worker; used only on the worker thread
  State state_ = State::idle;
  std::vector<Evaluation> committed_;
  std::vector<Evaluation> replay_;
  Candidate pending_;
  bool handed_out_ = false;
  std::uint64_t last_id_ = 0;
  double told_ = 0.0;
  bool stop_requested_ = false;
  std::string error_;
  nlopt_result result_ = NLOPT_SUCCESS;
  std::vector<double> best_x_;
  double best_value_ = 0.0;
};

void validate_box(const OptimizerSettings& s) {
  const std::size_t n = s.lower.size();
  if (n == 0 || s.upper.size() != n) {
    throw std::invalid_argument("nlopt optimizer: expected lower and upper of the same "
                                "non-zero size, got " + std::to_string(n) + " and " +
                                std::to_string(s.upper.size()));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.lower[i]) || !std::isfinite(s.upper[i]) || !(s.lower[i] < s.upper[i])) {
      throw std::invalid_argument("nlopt optimizer: expected finite lower < upper, got [" +
                                  std::to_string(s.lower[i]) + ", " +
                                  std::to_string(s.upper[i]) + "] at variable " +
                                  std::to_string(i));
    }
  }
  if (!s.start.empty()) {
    if (s.start.size() != n) {
      throw std::invalid_argument("nlopt optimizer: expected a start of size " +
                                  std::to_string(n) + ", got " + std::to_string(s.start.size()));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!(s.start[i] >= s.lower[i] && s.start[i] <= s.upper[i])) {
        throw std::invalid_argument("nlopt optimizer: start " + std::to_string(s.start[i]) +
                                    " outside [" + std::to_string(s.lower[i]) + ", " +
                                    std::to_string(s.upper[i]) + "] at variable " +
                                    std::to_string(i));
      }
    }
  }
  if (s.target && !std::isfinite(*s.target)) {
    throw std::invalid_argument("nlopt optimizer: expected a finite target");
  }
}

double parse_initial_step(const nlohmann::json& parameters) {
  if (!parameters.is_object()) {
    throw std::invalid_argument("nlopt optimizer: expected parameters to be an object, got " +
                                parameters.dump());
  }
  double initial_step = 0.25;
  for (const auto& [key, value] : parameters.items()) {
    if (key == "initial_step") {
      if (!value.is_number() || !(value.get<double>() > 0.0) || value.get<double>() > 1.0) {
        throw std::invalid_argument("nlopt optimizer: expected parameter initial_step in "
                                    "(0, 1] (fraction of the box), got " + value.dump());
      }
      initial_step = value.get<double>();
    } else {
      throw std::invalid_argument("nlopt optimizer: unknown parameter \"" + key +
                                  "\" (expected initial_step)");
    }
  }
  return initial_step;
}

}  // namespace

std::unique_ptr<Optimizer> make_nlopt_optimizer(const std::string& algorithm,
                                                const OptimizerSettings& settings) {
  const nlopt_algorithm id = lookup_algorithm(algorithm);
  validate_box(settings);
  const double initial_step = parse_initial_step(settings.parameters);
  std::vector<double> start = settings.start;
  if (start.empty()) {  // a seeded point in the box, the same on every machine
    Xoshiro256 rng(settings.seed);
    for (std::size_t i = 0; i < settings.lower.size(); ++i) {
      start.push_back(rng.uniform(settings.lower[i], settings.upper[i]));
    }
  }
  return std::make_unique<NloptOptimizer>(algorithm, id, settings, initial_step,
                                          std::move(start));
}

}  // namespace imp::learn
