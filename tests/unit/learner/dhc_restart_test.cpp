// DHC's restart rule for the paper's function fit (tests/unit/learner/function_fit_test.cpp):
// network 1-5-1, weights in [-10, 10], MSE < 0.01 over the 101 points of
// sin 2x + 2 exp(-16 x^2), within 40000 evaluations, for each of seeds 1-6.
// The rule: every climb starts with steps of 0.05 of the box and restarts are uniform random
// points ({"initial_step": 0.05, "restart": "uniform"}). The defaults (0.25, "diverse" with half
// the distance to the nearest optimum) reach it in 2 of the 6: step doubling from a large first
// step drives the weights into tanh saturation at the bounds. The defaults stay: with an
// initial step of 0.05 DHC's climbs on the 10-D sphere end short of the optimum (f = 2.7e-3
// after 20000 evaluations, tests/unit/learner/dhc_test.cpp needs 1e-6), see
// docs/optimizer-benchmarks.md. Over seeds 1-20 this rule reaches it in 16 of 20.
#include "imp/learner/dhc.hpp"
#include "imp/policy/network.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::learn {
namespace {

using policy::Activation;
using policy::FeedForwardNetwork;

TEST(DhcRestarts, SmallStepsAndUniformRestartsFitThePapersNetworkOnSixOfSixSeeds) {
  const FeedForwardNetwork net({1, 5, 1}, Activation::linear);
  std::vector<double> xs, ys;
  for (int i = 0; i <= 100; ++i) {
    const double x = -1.0 + 0.02 * i;
    xs.push_back(x);
    ys.push_back(std::sin(2 * x) + 2 * std::exp(-16 * x * x));
  }
  auto mse = [&](const std::vector<double>& w) {
    double s = 0.0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const double e = net.forward(w, {xs[i]})[0] - ys[i];
      s += e * e;
    }
    return s / static_cast<double>(xs.size());
  };
  // Measured: 25716, 6328, 5592, 11748, 36657, 1935 evaluations for seeds 1-6.
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    OptimizerSettings settings;
    settings.lower.assign(16, -10.0);
    settings.upper.assign(16, 10.0);
    settings.budget = 40000;
    settings.target = 0.01;
    settings.seed = seed;
    settings.parameters = {{"initial_step", 0.05}, {"restart", "uniform"}};
    auto dhc = make_dhc(settings);
    run_sequential(*dhc, mse);
    EXPECT_LT(dhc->best_value(), 0.01) << "seed " << seed << " after " << dhc->progress().evaluations;
  }
}

}  // namespace
}  // namespace imp::learn
