// The paper's benchmark as a test: network 1-5-1 trained by DHC fits
// f(x) = sin 2x + 2 exp(-16 x^2) on [-1, 1] (101 points) to MSE < 0.01 with a fixed seed.
#include "imp/learner/dhc.hpp"
#include "imp/policy/network.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::learn {
namespace {

TEST(FunctionFit, DhcTrainsThePapersNetworkToMseBelowOneHundredth) {
  const policy::FeedForwardNetwork net({1, 5, 1}, policy::Activation::linear);
  ASSERT_EQ(net.weight_count(), 16u);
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
  OptimizerSettings settings;
  settings.lower.assign(16, -10.0);  // bounded weights (DHC.md: step doubling chases saturation)
  settings.upper.assign(16, 10.0);
  settings.budget = 40000;
  settings.target = 0.01;
  settings.seed = 1;

















  auto dhc = make_dhc(settings);
  run_sequential(*dhc, mse);
  // Measured here: seed 1 gets below 0.01 after 5438 evaluations. Over seeds 1-6 within 40000
  // evaluations: 2 of 6 with the default "diverse" restarts, 5 of 6 with uniform restarts or
  // initial_step 0.05 (DHC.md: an independent implementation needed a median of 3794).
  EXPECT_LT(dhc->best_value(), 0.01) << "after " << dhc->progress().evaluations;
  EXPECT_EQ(mse(dhc->best_x()), dhc->best_value());
}

}  // namespace
}  // namespace imp::learn
