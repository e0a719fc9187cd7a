#include "imp/learner/optimizer.hpp"

#include "imp/learner/cmaes.hpp"
#include "imp/learner/dhc.hpp"
#include "imp/learner/nlopt_optimizer.hpp"
#include "imp/learner/restart_optimizer.hpp"

#include <stdexcept>

namespace imp::learn {

std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm,
                                          const OptimizerSettings& settings) {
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

void run_sequential(Optimizer& optimizer,
                    const std::function<double(const std::vector<double>&)>& f) {
  while (!optimizer.done()) {
    const auto candidate = optimizer.ask();
    if (!candidate) break;
    optimizer.tell(candidate->id, f(candidate->x));
  }
}

}  // namespace imp::learn
