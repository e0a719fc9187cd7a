#include "imp/learner/optimizer.hpp"

#include "imp/learner/dhc.hpp"
#include "imp/learner/nlopt_optimizer.hpp"

#include <stdexcept>

namespace imp::learn {

std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm,
                                          const OptimizerSettings& settings) {
  if (algorithm == "dhc") return make_dhc(settings);
  return make_nlopt_optimizer(algorithm, settings);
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
