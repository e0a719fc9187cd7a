// Restarts of a local optimizer (see restart_optimizer.hpp).
#include "imp/learner/restart_optimizer.hpp"
#include "imp/learner/saved_state.hpp"

#include "imp/common/random.hpp"

#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

namespace imp::learn {
namespace {

class Restarting final : public Optimizer {
 public:
  Restarting(std::string name, OptimizerFactory make, const OptimizerSettings& settings)
      : name_(std::move(name)), make_(std::move(make)), settings_(settings),
        rng_(Xoshiro256(settings.seed ^ 0x5EED5EED5EED5EEDULL).state()) {
    run_settings_ = settings_;
    inner_ = make_(run_settings_);
  }

  std::string name() const override { return name_; }
  std::size_t generation_size() const override { return inner_->generation_size(); }

  std::optional<Candidate> ask() override {
    if (done()) return std::nullopt;
    if (inner_->done() && run_in_flight_.empty()) next_run();
    auto c = inner_->ask();
    if (!c) return std::nullopt;
    const std::uint64_t id = next_id_++;
    run_in_flight_[id] = c->id;
    ++asked_;
    // No speculation chain passes through: this wrapper reports no resolutions
    // (take_resolved), so a candidate answered moot would never be seen discarded. (The
    // methods it wraps, NLopt's local ones, ask one candidate at a time anyway.)
    return Candidate{id, std::move(c->x)};
  }

  void tell(std::uint64_t id, double value) override {
    const auto it = run_in_flight_.find(id);
    if (it == run_in_flight_.end()) {
      if (id < next_id_) return;  // a candidate of an earlier run, or told twice
      throw std::invalid_argument(name_ + ": tell for candidate " + std::to_string(id) +
                                  ", which was never asked");
    }
    const std::uint64_t inner_id = it->second;
    run_in_flight_.erase(it);
    inner_->tell(inner_id, value);
    note_best();
  }

  bool done() const override {
    if (evaluations() >= settings_.budget) return true;
    return settings_.target && have_best_ && reached(best_value_);
  }

  OptimizerProgress progress() const override {
    OptimizerProgress p = inner_->progress();
    p.evaluations = evaluations();
    p.evaluations_asked = asked_;
    p.best_value = best_value_;
    p.restarts = restarts_ + p.restarts;
    return p;
  }

  std::vector<double> best_x() const override { return have_best_ ? best_x_ : std::vector<double>{}; }
  double best_value() const override { return best_value_; }

  nlohmann::json save() const override {
    return {{"algorithm", name_},
            {"wrapper", "restart"},
            {"dimension", settings_.lower.size()},
            {"restarts", restarts_},
            {"finished_evaluations", finished_evaluations_},
            {"rng", rng_},
            {"best_x", best_x_},
            {"best_value", have_best_ ? nlohmann::json(best_value_) : nlohmann::json()},
            {"have_best", have_best_},
            {"run_start", run_settings_.start},
            {"run_seed", run_settings_.seed},
            {"run_budget", run_settings_.budget},
            {"run", inner_->save()},
            {"next_id", next_id_},
            {"asked", asked_}};
  }

  void restore(const nlohmann::json& j) override {
    if (j.value("wrapper", "") != "restart" || j.value("algorithm", "") != name_ ||
        saved::integer_or<std::size_t>(j, "dimension", 0) != settings_.lower.size()) {
      throw std::invalid_argument(name_ + ": the saved state is not a restarting " + name_ +
                                  " state of this dimension");
    }
    restarts_ = saved::integer<std::size_t>(j, "restarts");
    finished_evaluations_ = saved::integer<std::size_t>(j, "finished_evaluations");
    rng_ = saved::rng(j);
    have_best_ = j.at("have_best").get<bool>();
    best_x_ = j.at("best_x").get<std::vector<double>>();
    best_value_ = have_best_ ? j.at("best_value").get<double>() : 0.0;
    run_settings_ = settings_;
    run_settings_.start = j.at("run_start").get<std::vector<double>>();
    run_settings_.seed = saved::integer<std::uint64_t>(j, "run_seed");
    run_settings_.budget = saved::integer<std::size_t>(j, "run_budget");
    inner_ = make_(run_settings_);
    inner_->restore(j.at("run"));
    next_id_ = saved::integer<std::uint64_t>(j, "next_id");
    asked_ = saved::integer<std::size_t>(j, "asked");
    run_in_flight_.clear();
  }

 private:
  std::size_t evaluations() const { return finished_evaluations_ + inner_->progress().evaluations; }

  bool better(double a, double b) const {
    return settings_.goal == Goal::minimize ? a < b : a > b;
  }
  bool reached(double v) const {
    return settings_.goal == Goal::minimize ? v <= *settings_.target : v >= *settings_.target;
  }

  void note_best() {
    if (inner_->progress().evaluations == 0) return;
    const double v = inner_->best_value();
    if (!std::isfinite(v)) return;
    if (!have_best_ || better(v, best_value_)) {
      best_value_ = v;
      best_x_ = inner_->best_x();
      have_best_ = true;
    }
  }

  void next_run() {
    finished_evaluations_ += inner_->progress().evaluations;
    Xoshiro256 rng(rng_);
    run_settings_ = settings_;
    run_settings_.start.clear();
    for (std::size_t i = 0; i < settings_.lower.size(); ++i) {
      run_settings_.start.push_back(rng.uniform(settings_.lower[i], settings_.upper[i]));
    }
    run_settings_.seed = rng.next();
    rng_ = rng.state();
    run_settings_.budget = settings_.budget - finished_evaluations_;
    ++restarts_;
    inner_ = make_(run_settings_);
  }

  std::string name_;
  OptimizerFactory make_;
  OptimizerSettings settings_;
  OptimizerSettings run_settings_;
  std::unique_ptr<Optimizer> inner_;
  Xoshiro256::State rng_;
  std::size_t restarts_ = 0;
  std::size_t finished_evaluations_ = 0;
  std::vector<double> best_x_;
  double best_value_ = 0.0;
  bool have_best_ = false;
  std::map<std::uint64_t, std::uint64_t> run_in_flight_;  // our id -> the run's id
  std::uint64_t next_id_ = 1;
  std::size_t asked_ = 0;
};

}  // namespace

std::unique_ptr<Optimizer> make_restarting(const std::string& name, OptimizerFactory make,
                                           const OptimizerSettings& settings) {
  return std::make_unique<Restarting>(name, std::move(make), settings);
}

}  // namespace imp::learn
