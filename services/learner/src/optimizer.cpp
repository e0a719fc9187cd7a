#include "imp/learner/optimizer.hpp"

#include "imp/learner/cmaes.hpp"
#include "imp/learner/dhc.hpp"
#include "imp/learner/independent_runs.hpp"
#include "imp/learner/nlopt_optimizer.hpp"
#include "imp/learner/restart_optimizer.hpp"

#include <stdexcept>

namespace imp::learn {

namespace {

std::unique_ptr<Optimizer> make_one(const std::string& algorithm, const OptimizerSettings& settings);

// Parameter "independent_runs": K (default 1) runs of the algorithm at once (independent_runs.hpp).
std::size_t independent_runs(const std::string& algorithm, const OptimizerSettings& settings) {
  if (!settings.parameters.is_object() || !settings.parameters.contains("independent_runs")) return 1;
  const auto& k = settings.parameters.at("independent_runs");
  if (!k.is_number_integer() || k.get<std::int64_t>() < 1 ||
      k.get<std::int64_t>() > static_cast<std::int64_t>(kMaxIndependentRuns)) {
    throw std::invalid_argument(algorithm + ": parameter 'independent_runs' must be an integer in [1, " +
                                std::to_string(kMaxIndependentRuns) + "], got " + k.dump().substr(0, 40));
  }
  return static_cast<std::size_t>(k.get<std::int64_t>());
}

}  // namespace

std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm,
                                          const OptimizerSettings& settings) {
  const std::size_t runs = independent_runs(algorithm, settings);
  OptimizerSettings one = settings;
  if (one.parameters.is_object()) one.parameters.erase("independent_runs");
  if (runs == 1) return make_one(algorithm, one);
  return make_independent_runs(
      algorithm, runs, [algorithm](const OptimizerSettings& s) { return make_one(algorithm, s); }, one);
}

namespace {

std::unique_ptr<Optimizer> make_one(const std::string& algorithm, const OptimizerSettings& settings) {
  if (algorithm == "dhc") return make_dhc(settings);
  if (algorithm == "cmaes") return make_cmaes(settings);
  // NLopt's local methods stop when they converge; by default they are restarted at random
  // points so that they use the whole budget (parameter "restart": false turns this off).
  const bool local = algorithm == "bobyqa" || algorithm == "neldermead" || algorithm == "sbplx";
  OptimizerSettings inner = settings;
  bool restart = local;
  if (settings.parameters.is_object() && settings.parameters.contains("restart")) {
    const auto& r = settings.parameters.at("restart");
    if (!r.is_boolean() || !local) {
      throw std::invalid_argument(algorithm + ": parameter 'restart' must be true or false, and "
                                              "only for the local methods bobyqa, neldermead, sbplx");
    }
    restart = r.get<bool>();
    inner.parameters.erase("restart");
  }
  if (!restart) return make_nlopt_optimizer(algorithm, inner);
  return make_restarting(
      algorithm, [algorithm](const OptimizerSettings& s) { return make_nlopt_optimizer(algorithm, s); },
      inner);
}

}  // namespace

void run_sequential(Optimizer& optimizer,
                    const std::function<double(const std::vector<double>&)>& f) {
  while (!optimizer.done()) {
    const auto candidate = optimizer.ask();
    if (!candidate) break;
    optimizer.tell(candidate->id, f(candidate->x));
  }
}

}  // namespace imp::learn
