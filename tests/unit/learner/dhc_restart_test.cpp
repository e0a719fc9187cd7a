// DHC's default rule on the paper's function fit (tests/unit/learner/function_fit_test.cpp):
// network 1-5-1, weights in [-10, 10], MSE < 0.01 over the 101 points of
// sin 2x + 2 exp(-16 x^2), within 20000 evaluations (the optimizer bench's budget), for each
// of seeds 1-6. The defaults (services/learner/src/dhc.cpp, Params): uniform restarts, climbs
// that end at steps of 1e-5 of the box, and a success's opposite vector kept at a quarter of
// the successful vector at least. Yuret's literal rules ({"restart": "diverse", "min_step":
// 1e-7, "opposite": "halve"}, the defaults before 2026-12-23) reach it in 2 of these 6 seeds
// within 20000 evaluations (7 of 20 seeds in the bench); the defaults in 18 of 20 (docs/optimizer-benchmarks.md).
#include "imp/learner/dhc.hpp"
#include "imp/policy/network.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::learn {
namespace {

using policy::Activation;
using policy::FeedForwardNetwork;

// The paper's network, its target and the mean squared error of a weight vector.
double fit_mse(const std::vector<double>& w) {
  static const FeedForwardNetwork net({1, 5, 1}, Activation::linear);
  double s = 0.0;
  for (int i = 0; i <= 100; ++i) {
    const double x = -1.0 + 0.02 * i;
    const double e = net.forward(w, {x})[0] - (std::sin(2 * x) + 2 * std::exp(-16 * x * x));
    s += e * e;
  }
  return s / 101.0;
}

std::unique_ptr<Optimizer> fit_dhc(std::uint64_t seed, const nlohmann::json& parameters) {
  OptimizerSettings settings;
  settings.lower.assign(16, -10.0);
  settings.upper.assign(16, 10.0);
  settings.budget = 20000;
  settings.target = 0.01;
  settings.seed = seed;
  settings.parameters = parameters;
  auto dhc = make_dhc(settings);
  run_sequential(*dhc, fit_mse);
  return dhc;
}

TEST(DhcRestarts, TheDefaultsFitThePapersNetworkOnSixOfSixSeeds) {
  // Measured: 4759, 1209, 547, 19833, 12457, 15153 evaluations for seeds 1-6.
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const auto dhc = fit_dhc(seed, nlohmann::json::object());
    EXPECT_LT(dhc->best_value(), 0.01) << "seed " << seed << " after " << dhc->progress().evaluations;
  }
}

// The comparison that motivated the defaults: Yuret's literal rules miss most of these seeds
// (measured: seeds 2, 4, 5, 6 end at best MSE 0.0128, 0.0707, 0.0919, 0.0164 after 20000
// evaluations; seeds 1 and 3 fit in 5438 and 617).
TEST(DhcRestarts, YuretsLiteralRulesMissMostOfTheSameSeeds) {
  int fitted = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const auto dhc = fit_dhc(seed, {{"restart", "diverse"}, {"min_step", 1e-7}, {"opposite", "halve"}});
    if (dhc->best_value() < 0.01) ++fitted;
  }
  EXPECT_EQ(fitted, 2);
}

}  // namespace
}  // namespace imp::learn
