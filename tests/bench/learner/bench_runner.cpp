#include "bench_runner.hpp"

#include "imp/common/random.hpp"
#include "imp/learner/optimizer.hpp"

#include <nlopt.h>

#include <algorithm>
#include <stdexcept>

namespace bench {
namespace {

/// Bookkeeping shared by the optimizer and L-BFGS runs.
struct Recorder {
  const Problem& problem;
  bool record_trace;
  RunResult result;

  Recorder(const Problem& p, bool trace) : problem(p), record_trace(trace) {
    result.evaluations_to.assign(p.targets.size(), kNotReached);
  }
  /// Notes one evaluation's score; true once the last (hardest) target is reached.
  bool note(const std::vector<double>& x, double score) {
    ++result.evaluations;
    if (score < result.best_score) {
      result.best_score = score;
      result.best_x = x;
    }
    for (std::size_t t = 0; t < problem.targets.size(); ++t) {
      if (result.evaluations_to[t] == kNotReached && score <= problem.targets[t]) {
        result.evaluations_to[t] = result.evaluations;
      }
    }
    if (record_trace) result.trace.push_back(result.best_score);
    return result.evaluations_to.back() != kNotReached;
  }
  bool exhausted() const { return result.evaluations >= problem.budget; }
};

std::vector<double> uniform_point(const std::vector<double>& lo, const std::vector<double>& hi,
                                  imp::Xoshiro256& rng) {
  std::vector<double> x(lo.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = rng.uniform(lo[i], hi[i]);
  return x;
}

}  // namespace

std::vector<double> start_point(const Problem& problem, std::uint64_t seed) {
  imp::Xoshiro256 rng(seed * 7919 + 17);
  return uniform_point(problem.start_lower, problem.start_upper, rng);
}

RunResult run_method(const Method& method, const Problem& problem, std::uint64_t seed,
                     const std::vector<double>& start, bool record_trace) {
  Recorder rec(problem, record_trace);
  imp::Xoshiro256 restart_rng(seed ^ 0xA5A5A5A5ULL);
  std::vector<double> x0 = start;
  std::size_t internal_restarts = 0;  // DHC's own climbs after the first
  for (std::size_t attempt = 0; !rec.exhausted(); ++attempt) {
    rec.result.restarts = attempt + internal_restarts;
    imp::learn::OptimizerSettings s;
    s.lower = problem.lower;
    s.upper = problem.upper;
    s.budget = problem.budget - rec.result.evaluations;
    if (!problem.noisy) s.target = problem.targets.back();
    s.seed = seed * 1000 + attempt;
    s.start = x0;
    s.parameters = method.parameters;
    auto opt = imp::learn::make_optimizer(method.algorithm, s);
    bool reached = false;
    while (!opt->done() && !reached) {
      const auto c = opt->ask();
      if (!c) break;
      const std::size_t k = rec.result.evaluations;
      const double observed = problem.observe(c->x, k, seed);
      const double score = problem.noisy ? problem.score(c->x) : observed;
      reached = rec.note(c->x, score);
      opt->tell(c->id, observed);
    }
    internal_restarts += opt->progress().restarts;
    rec.result.restarts = attempt + internal_restarts;
    if (reached) break;
    if (opt->progress().evaluations == 0) break;  // nothing left to try
    x0 = uniform_point(problem.start_lower, problem.start_upper, restart_rng);
  }
  return rec.result;
}

namespace {

struct LbfgsContext {
  const FitData* data;
  Recorder* rec;
  std::vector<double> grad;
  bool reached = false;
};

double lbfgs_objective(unsigned n, const double* x, double* grad, void* ctx_ptr) {
  auto* ctx = static_cast<LbfgsContext*>(ctx_ptr);
  const std::vector<double> w(x, x + n);
  const double f = ctx->data->mse_gradient(w, ctx->grad);
  if (grad != nullptr) std::copy(ctx->grad.begin(), ctx->grad.end(), grad);
  ctx->reached = ctx->rec->note(w, f) || ctx->reached;
  return f;
}

}  // namespace

RunResult run_lbfgs(const FitData& data, const Problem& problem, std::uint64_t seed,
                    const std::vector<double>& start, bool record_trace) {
  Recorder rec(problem, record_trace);
  imp::Xoshiro256 restart_rng(seed ^ 0xA5A5A5A5ULL);
  std::vector<double> x = start;
  for (std::size_t attempt = 0; !rec.exhausted(); ++attempt) {
    const unsigned n = static_cast<unsigned>(x.size());
    nlopt_opt opt = nlopt_create(NLOPT_LD_LBFGS, n);
    if (opt == nullptr) throw std::runtime_error("nlopt_create(LD_LBFGS) failed");
    LbfgsContext ctx{&data, &rec, {}, false};
    nlopt_set_lower_bounds(opt, problem.lower.data());
    nlopt_set_upper_bounds(opt, problem.upper.data());
    nlopt_set_min_objective(opt, lbfgs_objective, &ctx);
    nlopt_set_maxeval(opt, static_cast<int>(problem.budget - rec.result.evaluations));
    nlopt_set_stopval(opt, problem.targets.back());
    nlopt_set_ftol_rel(opt, 1e-15);
    double f = 0.0;
    const std::size_t before = rec.result.evaluations;
    nlopt_optimize(opt, x.data(), &f);
    nlopt_destroy(opt);
    if (ctx.reached || rec.result.evaluations == before) break;
    rec.result.restarts = attempt + 1;
    x = uniform_point(problem.start_lower, problem.start_upper, restart_rng);
  }
  return rec.result;
}

}  // namespace bench
