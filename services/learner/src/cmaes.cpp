// CMA-ES behind ask/tell (see cmaes.hpp).
#include "imp/learner/cmaes.hpp"
#include "imp/learner/saved_state.hpp"

#include "imp/common/random.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace imp::learn {
namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
constexpr double kInf = std::numeric_limits<double>::infinity();

nlohmann::json cost_to_json(double c) { return std::isinf(c) ? nlohmann::json("inf") : nlohmann::json(c); }
double cost_from_json(const nlohmann::json& j) { return j.is_string() ? kInf : j.get<double>(); }

std::vector<double> to_std(const Vec& v) { return {v.data(), v.data() + v.size()}; }
Vec from_std(const std::vector<double>& v) { return Eigen::Map<const Vec>(v.data(), static_cast<Eigen::Index>(v.size())); }

struct Params {
  double initial_step = 0.3;
  std::size_t population = 0;  // 0: the default 4 + floor(3 ln n)
  enum Restart { ipop, same, none } restart = ipop;
  double tol_x = 1e-11;
  double tol_fun = 1e-12;
};

Params parse_params(const nlohmann::json& p) {
  if (!p.is_object()) throw std::invalid_argument("cmaes: parameters must be an object");
  Params out;
  for (const auto& item : p.items()) {
    const std::string& k = item.key();
    const auto& v = item.value();
    auto number = [&](double lo, double hi) {
      if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi)) {
        throw std::invalid_argument("cmaes: parameter '" + k + "' must be a number in [" +
                                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
      }
      return v.get<double>();
    };
    if (k == "initial_step") {
      out.initial_step = number(1e-12, 1.0);
    } else if (k == "population") {
      if (!v.is_number_integer() || v.get<long long>() < 2 || v.get<long long>() > 100000) {
        throw std::invalid_argument("cmaes: parameter 'population' must be an integer in [2, 100000]");
      }
      out.population = v.get<std::size_t>();
    } else if (k == "restart") {
      if (v == "ipop") out.restart = Params::ipop;
      else if (v == "same") out.restart = Params::same;
      else if (v == "none") out.restart = Params::none;
      else throw std::invalid_argument("cmaes: parameter 'restart' must be \"ipop\", \"same\" or \"none\"");
    } else if (k == "tol_x") {
      out.tol_x = number(0.0, 1.0);
    } else if (k == "tol_fun") {
      out.tol_fun = number(0.0, 1.0);
    } else {
      throw std::invalid_argument("cmaes: unknown parameter '" + k +
                                  "' (expected initial_step, population, restart, tol_x, tol_fun)");
    }
  }
  return out;
}

// Strategy constants for dimension n and population lambda (the tutorial's defaults).
struct Strategy {
  std::size_t lambda = 0, mu = 0;
  Vec weights;
  double mueff = 0, cc = 0, cs = 0, c1 = 0, cmu = 0, damps = 0, chi_n = 0;

  Strategy() = default;
  Strategy(std::size_t n_, std::size_t lambda_) : lambda(lambda_), mu(lambda_ / 2) {
    const double n = static_cast<double>(n_);
    weights.resize(static_cast<Eigen::Index>(mu));
    for (std::size_t i = 0; i < mu; ++i) {
      weights[static_cast<Eigen::Index>(i)] =
          std::log(static_cast<double>(lambda) / 2.0 + 0.5) - std::log(static_cast<double>(i + 1));
    }
    weights /= weights.sum();
    mueff = 1.0 / weights.squaredNorm();
    cc = (4.0 + mueff / n) / (n + 4.0 + 2.0 * mueff / n);
    cs = (mueff + 2.0) / (n + mueff + 5.0);
    c1 = 2.0 / ((n + 1.3) * (n + 1.3) + mueff);
    cmu = std::min(1.0 - c1, 2.0 * (mueff - 2.0 + 1.0 / mueff) / ((n + 2.0) * (n + 2.0) + mueff));
    damps = 1.0 + 2.0 * std::max(0.0, std::sqrt((mueff - 1.0) / (n + 1.0)) - 1.0) + cs;
    chi_n = std::sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
  }
};

struct Sample {
  Vec u;             // the projected point, box-normalised
  double cost = kInf;
  bool told = false;
  bool asked = false;
};

class Cmaes final : public Optimizer {
 public:
  explicit Cmaes(const OptimizerSettings& s) : settings_(s), params_(parse_params(s.parameters)) {
    n_ = s.lower.size();
    if (n_ == 0 || s.upper.size() != n_) {
      throw std::invalid_argument("cmaes: lower and upper must have the same, non-zero size");
    }
    for (std::size_t i = 0; i < n_; ++i) {
      if (!(std::isfinite(s.lower[i]) && std::isfinite(s.upper[i]) && s.lower[i] < s.upper[i])) {
        throw std::invalid_argument("cmaes: bounds of variable " + std::to_string(i) +
                                    ": expected finite lower < upper");
      }
    }
    if (s.target && !std::isfinite(*s.target)) throw std::invalid_argument("cmaes: expected a finite target");
    if (!s.start.empty()) {
      if (s.start.size() != n_) throw std::invalid_argument("cmaes: start has the wrong size");
      for (std::size_t i = 0; i < n_; ++i) {
        if (!(s.start[i] >= s.lower[i] && s.start[i] <= s.upper[i])) {
          throw std::invalid_argument("cmaes: start[" + std::to_string(i) + "] outside the bounds");
        }
      }
    }
    rng_ = Xoshiro256(s.seed).state();
    lambda_ = params_.population ? params_.population
                                 : 4 + static_cast<std::size_t>(std::floor(3.0 * std::log(static_cast<double>(n_))));
    Vec mean(static_cast<Eigen::Index>(n_));
    if (!s.start.empty()) {
      mean = to_unit(s.start);
    } else {
      Xoshiro256 rng(rng_);
      for (Eigen::Index i = 0; i < mean.size(); ++i) mean[i] = rng.uniform();
      rng_ = rng.state();
    }
    begin_strategy(mean);
    sample_generation();
  }

  std::string name() const override { return "cmaes"; }
  std::size_t generation_size() const override { return lambda_; }

  std::optional<Candidate> ask() override {
    if (done()) return std::nullopt;
    if (evaluations_ + in_flight_ >= settings_.budget) return std::nullopt;
    // Samples are asked in order; one told before a restore was asked then (restore()).
    while (next_unasked_ < population_.size() && population_[next_unasked_].asked) ++next_unasked_;
    if (next_unasked_ == population_.size()) return std::nullopt;  // out; the update waits for the values
    const std::size_t k = next_unasked_++;
    Sample& p = population_[k];
    p.asked = true;
    ++asked_;
    ++in_flight_;
    return Candidate{first_id_ + k, to_real(p.u)};
  }

  void tell(std::uint64_t id, double value) override {
    if (id < first_id_) return;  // a sample of a finished generation (told twice): ignored
    const std::uint64_t k = id - first_id_;
    if (k >= population_.size() || !population_[k].asked) {
      throw std::invalid_argument("cmaes: tell for candidate " + std::to_string(id) +
                                  ", which was never asked");
    }
    Sample& p = population_[k];
    if (p.told) return;
    p.told = true;
    --in_flight_;
    ++told_;
    p.cost = to_cost(value);
    ++evaluations_;
    if (!have_best_ || p.cost < best_cost_ || (p.cost == best_cost_ && id < best_id_)) {
      best_cost_ = p.cost;
      best_u_ = p.u;
      best_id_ = id;
      have_best_ = true;
    }
    if (told_ == population_.size()) {
      update();
      sample_generation();
    }
  }

  bool done() const override {
    if (evaluations_ >= settings_.budget) return true;
    return settings_.target && have_best_ && best_cost_ <= to_cost(*settings_.target);
  }

  OptimizerProgress progress() const override {
    OptimizerProgress p;
    p.evaluations = evaluations_;
    p.evaluations_asked = asked_;
    p.best_value = from_cost(best_cost_);
    p.current_value = from_cost(last_generation_best_);
    p.step_size = sigma_ * d_.maxCoeff();
    p.restarts = restarts_;
    return p;
  }

  std::vector<double> best_x() const override {
    return have_best_ ? to_real(best_u_) : std::vector<double>{};
  }
  double best_value() const override { return from_cost(best_cost_); }

  // The generation's samples are not saved: restore() draws them again from the random state
  // they were drawn from. They were four fifths of a checkpoint at population 768 (42 of
  // 55 KB) and most of the CPU its state took to build.
  nlohmann::json save() const override {
    std::vector<std::vector<double>> c(n_);
    for (std::size_t i = 0; i < n_; ++i) c[i] = to_std(cov_.row(static_cast<Eigen::Index>(i)).transpose());
    nlohmann::json costs = nlohmann::json::array(), told = nlohmann::json::array();
    for (const Sample& p : population_) {
      costs.push_back(cost_to_json(p.cost));
      told.push_back(p.told);
    }
    nlohmann::json history = nlohmann::json::array();
    for (double h : history_) history.push_back(cost_to_json(h));
    nlohmann::json state = {{"algorithm", "cmaes"},
            {"dimension", n_},
            {"lambda", lambda_},
            {"mean", to_std(mean_)},
            {"sigma", sigma_},
            {"cov", c},
            {"pc", to_std(pc_)},
            {"ps", to_std(ps_)},
            {"generation", generation_},
            {"history", history},
            {"generation_rng", generation_rng_},
            {"sample_costs", costs},
            {"sample_told", told},
            {"first_id", first_id_},
            {"rng", rng_},
            {"evaluations", evaluations_},
            {"asked", asked_},
            {"restarts", restarts_},
            {"best_u", to_std(best_u_)},
            {"best_cost", cost_to_json(best_cost_)},
            {"best_id", best_id_},
            {"have_best", have_best_},
            {"last_generation_best", cost_to_json(last_generation_best_)}};
    if (samples_saved_) {
      // A generation restored from a state that held its samples: the random state it was
      // drawn from is unknown, so its samples go on being saved until the next generation.
      state.erase("generation_rng");
      nlohmann::json samples = nlohmann::json::array();
      for (const Sample& p : population_) samples.push_back(to_std(p.u));
      state["samples"] = std::move(samples);
    }
    return state;
  }

  void restore(const nlohmann::json& j) override {
    if (j.value("algorithm", "") != "cmaes" || saved::integer_or<std::size_t>(j, "dimension", 0) != n_) {
      throw std::invalid_argument("cmaes: the saved state is not a CMA-ES state of this dimension");
    }
    // A saved state is outside input (a checkpoint file): sizes checked before use.
    const auto sized = [&](const char* key, std::size_t expected) {
      auto v = j.at(key).get<std::vector<double>>();
      if (v.size() != expected) {
        throw std::invalid_argument(std::string("cmaes: saved state: ") + key + " has " +
                                    std::to_string(v.size()) + " numbers, expected " +
                                    std::to_string(expected));
      }
      return v;
    };
    lambda_ = saved::integer<std::size_t>(j, "lambda");
    if (lambda_ < 2 || lambda_ > 100000) {
      throw std::invalid_argument("cmaes: saved state: lambda " + std::to_string(lambda_) +
                                  " is not in [2, 100000]");
    }
    strategy_ = Strategy(n_, lambda_);
    mean_ = from_std(sized("mean", n_));
    sigma_ = j.at("sigma").get<double>();
    const auto c = j.at("cov").get<std::vector<std::vector<double>>>();
    if (c.size() != n_) throw std::invalid_argument("cmaes: saved state: cov is not n x n");
    cov_.resize(static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(n_));
    for (std::size_t r = 0; r < n_; ++r) {
      if (c[r].size() != n_) {
        throw std::invalid_argument("cmaes: saved state: cov row " + std::to_string(r) + " has " +
                                    std::to_string(c[r].size()) + " numbers, expected " +
                                    std::to_string(n_));
      }
      for (std::size_t k = 0; k < n_; ++k) {
        cov_(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = c[r][k];
      }
    }
    // B and D are a function of C: decomposed again, they are those the samples were drawn
    // with (after a restart, the identity the solver returns for C = I; a test checks both).
    decompose();
    const bool with_samples = j.contains("samples");  // a state saved before they were drawn again
    pc_ = from_std(sized("pc", n_));
    ps_ = from_std(sized("ps", n_));
    generation_ = saved::integer<std::size_t>(j, "generation");
    history_.clear();
    for (const auto& h : j.at("history")) history_.push_back(cost_from_json(h));
    const auto& costs = j.at("sample_costs");
    const auto& told = j.at("sample_told");
    rng_ = saved::rng(j);
    if (with_samples) {
      const auto samples = j.at("samples").get<std::vector<std::vector<double>>>();
      if (samples.size() > lambda_ || costs.size() != samples.size() ||
          told.size() != samples.size()) {
        throw std::invalid_argument("cmaes: saved state: samples, sample_costs and sample_told "
                                    "differ in length or exceed lambda");
      }
      for (const auto& u : samples) {
        if (u.size() != n_) throw std::invalid_argument("cmaes: saved state: a sample is not of size n");
      }
      population_.assign(samples.size(), Sample{});
      for (std::size_t k = 0; k < samples.size(); ++k) population_[k].u = from_std(samples[k]);
      generation_rng_ = {};
      samples_saved_ = true;
    } else {
      if (costs.size() != lambda_ || told.size() != lambda_) {
        throw std::invalid_argument("cmaes: saved state: sample_costs and sample_told have " +
                                    std::to_string(costs.size()) + " and " +
                                    std::to_string(told.size()) + " entries, expected lambda " +
                                    std::to_string(lambda_));
      }
      // The same draws as when the generation began; the random state they end in must be the
      // one saved, or the state is not one this code wrote.
      generation_rng_ = saved::rng(j, "generation_rng");
      samples_saved_ = false;
      const Xoshiro256::State after = rng_;
      rng_ = generation_rng_;
      draw_samples();
      if (rng_ != after) {
        throw std::invalid_argument("cmaes: saved state: generation_rng does not lead to rng "
                                    "after drawing the generation");
      }
    }
    for (std::size_t k = 0; k < population_.size(); ++k) {
      population_[k].cost = cost_from_json(costs.at(k));
      population_[k].told = told.at(k).get<bool>();
      population_[k].asked = population_[k].told;  // in flight at save: asked again
    }
    in_flight_ = 0;
    told_ = static_cast<std::size_t>(
        std::count_if(population_.begin(), population_.end(), [](const Sample& x) { return x.told; }));
    next_unasked_ = 0;
    first_id_ = saved::integer<std::uint64_t>(j, "first_id");
    evaluations_ = saved::integer<std::size_t>(j, "evaluations");
    asked_ = saved::integer<std::size_t>(j, "asked");
    restarts_ = saved::integer<std::size_t>(j, "restarts");
    best_u_ = from_std(j.at("best_u").get<std::vector<double>>());
    best_cost_ = cost_from_json(j.at("best_cost"));
    best_id_ = saved::integer<std::uint64_t>(j, "best_id");
    have_best_ = j.at("have_best").get<bool>();
    last_generation_best_ = cost_from_json(j.at("last_generation_best"));
    if (have_best_ && static_cast<std::size_t>(best_u_.size()) != n_) {
      throw std::invalid_argument("cmaes: saved state: best_u is not of size n");
    }
    if (evaluations_ > settings_.budget || asked_ < evaluations_) {
      throw std::invalid_argument("cmaes: saved state: evaluations " +
                                  std::to_string(evaluations_) + " exceed the budget or asked");
    }
  }

 private:
  double to_cost(double value) const {
    if (!std::isfinite(value)) return kInf;
    return settings_.goal == Goal::minimize ? value : -value;
  }
  double from_cost(double cost) const { return settings_.goal == Goal::minimize ? cost : -cost; }

  std::vector<double> to_real(const Vec& u) const {
    std::vector<double> x(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      const double lo = settings_.lower[i], hi = settings_.upper[i];
      x[i] = std::clamp(lo + u[static_cast<Eigen::Index>(i)] * (hi - lo), lo, hi);
    }
    return x;
  }
  Vec to_unit(const std::vector<double>& x) const {
    Vec u(static_cast<Eigen::Index>(n_));
    for (std::size_t i = 0; i < n_; ++i) {
      u[static_cast<Eigen::Index>(i)] = (x[i] - settings_.lower[i]) / (settings_.upper[i] - settings_.lower[i]);
    }
    return u;
  }

  void begin_strategy(const Vec& mean) {
    strategy_ = Strategy(n_, lambda_);
    mean_ = mean;
    sigma_ = params_.initial_step;
    const auto n = static_cast<Eigen::Index>(n_);
    cov_ = Mat::Identity(n, n);
    b_ = Mat::Identity(n, n);
    d_ = Vec::Ones(n);
    pc_ = Vec::Zero(n);
    ps_ = Vec::Zero(n);
    generation_ = 0;
    history_.clear();
  }

  void decompose() {
    cov_ = 0.5 * (cov_ + cov_.transpose()).eval();  // keep it exactly symmetric
    Eigen::SelfAdjointEigenSolver<Mat> eig(cov_);
    b_ = eig.eigenvectors();
    d_ = eig.eigenvalues().cwiseMax(1e-300).cwiseSqrt();
  }

  // Draws the whole generation now, so that the random stream does not depend on how the
  // samples are asked for.
  void sample_generation() {
    first_id_ = next_id_base();
    in_flight_ = 0;
    told_ = 0;
    next_unasked_ = 0;
    generation_rng_ = rng_;
    samples_saved_ = false;
    draw_samples();
  }

  // lambda samples from rng_ (advanced past them) with the current mean, step, B and D. The
  // last generation's samples are overwritten, not freed and allocated again (a heap vector
  // per sample and two temporaries each were half of the drawing's time).
  void draw_samples() {
    Xoshiro256 rng(rng_);
    auto normal = [&] {  // Box-Muller, one deviate per pair of uniforms (simple, and exact to restore)
      double u1 = rng.uniform();
      while (u1 <= 0.0) u1 = rng.uniform();
      const double u2 = rng.uniform();
      return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    };
    population_.resize(lambda_);
    const auto n = static_cast<Eigen::Index>(n_);
    Vec z(n), y(n);
    for (Sample& p : population_) {
      for (Eigen::Index i = 0; i < n; ++i) z[i] = normal();
      y.noalias() = b_ * d_.cwiseProduct(z);
      p.u = (mean_ + sigma_ * y).cwiseMax(0.0).cwiseMin(1.0);
      p.cost = kInf;
      p.told = false;
      p.asked = false;
    }
    rng_ = rng.state();
  }

  std::uint64_t next_id_base() const { return first_id_ + population_.size(); }

  void update() {
    const Strategy& st = strategy_;
    std::vector<std::size_t> order(population_.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return population_[a].cost < population_[b].cost;
    });
    last_generation_best_ = population_[order.front()].cost;
    const auto n = static_cast<Eigen::Index>(n_);
    const Vec old_mean = mean_;
    Vec mean = Vec::Zero(n);
    for (std::size_t i = 0; i < st.mu; ++i) mean += st.weights[static_cast<Eigen::Index>(i)] * population_[order[i]].u;
    const Vec yw = (mean - old_mean) / sigma_;
    const Mat inv_sqrt = b_ * d_.cwiseInverse().asDiagonal() * b_.transpose();
    ps_ = (1.0 - st.cs) * ps_ + std::sqrt(st.cs * (2.0 - st.cs) * st.mueff) * (inv_sqrt * yw);
    ++generation_;
    const double ps_norm = ps_.norm();
    const double hsig_lhs =
        ps_norm / std::sqrt(1.0 - std::pow(1.0 - st.cs, 2.0 * static_cast<double>(generation_))) / st.chi_n;
    const bool hsig = hsig_lhs < 1.4 + 2.0 / (static_cast<double>(n_) + 1.0);
    pc_ = (1.0 - st.cc) * pc_ + (hsig ? std::sqrt(st.cc * (2.0 - st.cc) * st.mueff) : 0.0) * yw;
    Mat rank_mu = Mat::Zero(n, n);
    for (std::size_t i = 0; i < st.mu; ++i) {
      const Vec y = (population_[order[i]].u - old_mean) / sigma_;
      rank_mu += st.weights[static_cast<Eigen::Index>(i)] * (y * y.transpose());
    }
    cov_ = (1.0 - st.c1 - st.cmu) * cov_ +
           st.c1 * (pc_ * pc_.transpose() + (hsig ? 0.0 : st.cc * (2.0 - st.cc)) * cov_) +
           st.cmu * rank_mu;
    sigma_ *= std::exp((st.cs / st.damps) * (ps_norm / st.chi_n - 1.0));
    sigma_ = std::min(sigma_, 1.0);  // a whole box: larger steps only clamp
    mean_ = mean;
    decompose();

    history_.push_back(last_generation_best_);
    const std::size_t window = 10 + static_cast<std::size_t>(std::ceil(30.0 * static_cast<double>(n_) / static_cast<double>(lambda_)));
    while (history_.size() > window) history_.pop_front();
    if (params_.restart != Params::none && should_restart(window, order)) restart();
  }

  bool should_restart(std::size_t window, const std::vector<std::size_t>& order) const {
    const double dmax = d_.maxCoeff(), dmin = d_.minCoeff();
    if (sigma_ * dmax < params_.tol_x) return true;
    if (dmax * dmax > 1e14 * dmin * dmin) return true;
    if (history_.size() < window) return false;
    double lo = kInf, hi = -kInf;
    for (double h : history_) {
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
    lo = std::min(lo, population_[order.front()].cost);
    hi = std::max(hi, population_[order.back()].cost);
    if (!std::isfinite(lo) || !std::isfinite(hi)) return false;
    return hi - lo <= params_.tol_fun * std::max(std::fabs(lo), std::fabs(hi)) + 1e-300;
  }

  void restart() {
    if (params_.restart == Params::ipop) lambda_ *= 2;
    Xoshiro256 rng(rng_);
    Vec mean(static_cast<Eigen::Index>(n_));
    for (Eigen::Index i = 0; i < mean.size(); ++i) mean[i] = rng.uniform();
    rng_ = rng.state();
    begin_strategy(mean);
    ++restarts_;
  }

  OptimizerSettings settings_;
  Params params_;
  std::size_t n_ = 0;
  std::size_t lambda_ = 0;
  Strategy strategy_;
  Vec mean_;
  double sigma_ = 0.3;
  Mat cov_, b_;
  Vec d_, pc_, ps_;
  std::size_t generation_ = 0;
  std::deque<double> history_;  // best cost of each recent generation
  std::vector<Sample> population_;
  std::uint64_t first_id_ = 1;  // id of population_[0]; ids run on across generations
  Xoshiro256::State rng_{};
  Xoshiro256::State generation_rng_{};  ///< rng_ before this generation was drawn
  bool samples_saved_ = false;  ///< this generation came from a state with its samples
  std::size_t evaluations_ = 0;
  std::size_t asked_ = 0;
  // The generation's counts, kept as samples are asked and told: a scan of the population per
  // ask and per tell was a fifth of a learner's CPU against a stub worker (population 96).
  std::size_t in_flight_ = 0;     // asked, not told
  std::size_t told_ = 0;          // told
  std::size_t next_unasked_ = 0;  // no sample before it is still to ask
  std::size_t restarts_ = 0;
  Vec best_u_;
  double best_cost_ = kInf;
  std::uint64_t best_id_ = 0;
  bool have_best_ = false;
  double last_generation_best_ = kInf;
};

}  // namespace

std::unique_ptr<Optimizer> make_cmaes(const OptimizerSettings& settings) {
  return std::make_unique<Cmaes>(settings);
}

}  // namespace imp::learn
