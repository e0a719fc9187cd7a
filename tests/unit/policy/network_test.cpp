// FeedForwardNetwork: hand-computed forward pass, weight layout and count, bias-only network,
// output activations, back-propagation against finite differences, size errors.
#include "imp/policy/network.hpp"

#include "imp/common/random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace imp::policy {
namespace {

// A 2-2-1 network chosen so that every activation is a round number. ln 3 is used because
// tanh(ln 3) = (9 - 1) / (9 + 1) = 0.8, so (tanh(ln 3) + 1) / 2 = 0.9.
//   inputs x = (1, 2)
//   hidden 0: weights (0.5, -0.25), bias 0      -> v = 0.5 - 0.5 + 0 = 0   -> h0 = 0.5
//   hidden 1: weights (L, L), bias -2L (L=ln 3) -> v = L + 2L - 2L = L     -> h1 = 0.9
//   output:   weights (1, -1), bias 0.4 + L     -> v = 0.5 - 0.9 + 0.4 + L = L
//   linear output: y = ln 3 = 1.0986...; tanh01 output: y = 0.9.
// Layout (network.hpp): neuron by neuron, its input weights then its bias.
const double kLn3 = std::log(3.0);
const std::vector<double> kWeights221 = {0.5,  -0.25, 0.0,         kLn3, kLn3,
                                         -2.0 * kLn3, 1.0, -1.0, 0.4 + kLn3};
const std::vector<double> kInputs221 = {1.0, 2.0};

TEST(FeedForwardNetwork, ForwardMatchesTheHandComputed221Example) {
  const FeedForwardNetwork linear({2, 2, 1}, Activation::linear);
  const auto y = linear.forward(kWeights221, kInputs221);
  ASSERT_EQ(y.size(), 1u);
  EXPECT_NEAR(y[0], kLn3, 1e-14);

  const FeedForwardNetwork squashed({2, 2, 1}, Activation::tanh01);
  EXPECT_NEAR(squashed.forward(kWeights221, kInputs221)[0], 0.9, 1e-14);
}

TEST(FeedForwardNetwork, WeightCountIsInputsPlusBiasTimesNeuronsPerLayer) {
  EXPECT_EQ(FeedForwardNetwork({2, 2, 1}, Activation::linear).weight_count(), 9u);
  EXPECT_EQ(FeedForwardNetwork({1, 5, 1}, Activation::linear).weight_count(), 16u);  // paper
  EXPECT_EQ(FeedForwardNetwork({3, 4, 2}, Activation::tanh01).weight_count(), 16u + 10u);
  EXPECT_EQ(FeedForwardNetwork({3, 4, 5, 2}, Activation::tanh01).weight_count(),
            16u + 25u + 12u);
  EXPECT_EQ(FeedForwardNetwork({0, 3}, Activation::tanh01).weight_count(), 3u);
  const FeedForwardNetwork net({3, 4, 2}, Activation::linear);
  EXPECT_EQ(net.input_count(), 3u);
  EXPECT_EQ(net.output_count(), 2u);
}

TEST(FeedForwardNetwork, ZeroInputNetworkGivesTheBiasOnlyConstant) {
  // 0 inputs, 2 hidden, 2 outputs: hidden j = (tanh(b_j) + 1) / 2, output k = w_k . h + b_k.
  const FeedForwardNetwork net({0, 2, 2}, Activation::linear);
  ASSERT_EQ(net.weight_count(), 2u + 6u);
  const std::vector<double> w = {0.3, -1.2, 1.0, 2.0, 0.5, -3.0, 0.25, 0.0};
  const double h0 = (std::tanh(0.3) + 1.0) / 2.0;
  const double h1 = (std::tanh(-1.2) + 1.0) / 2.0;
  const auto y = net.forward(w, {});
  ASSERT_EQ(y.size(), 2u);
  EXPECT_DOUBLE_EQ(y[0], 1.0 * h0 + 2.0 * h1 + 0.5);
  EXPECT_DOUBLE_EQ(y[1], -3.0 * h0 + 0.25 * h1 + 0.0);
  EXPECT_EQ(net.forward(w, {}), y);  // no state carried between calls
}

TEST(FeedForwardNetwork, Tanh01OutputIsTheSquashedLinearOutput) {
  const FeedForwardNetwork linear({3, 4, 2}, Activation::linear);
  const FeedForwardNetwork squashed({3, 4, 2}, Activation::tanh01);
  EXPECT_EQ(linear.output_activation(), Activation::linear);
  EXPECT_EQ(squashed.output_activation(), Activation::tanh01);
  Xoshiro256 rng(7);
  std::vector<double> w(linear.weight_count());
  for (int trial = 0; trial < 20; ++trial) {
    for (double& v : w) v = rng.uniform(-4.0, 4.0);
    const std::vector<double> x = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const auto a = linear.forward(w, x);
    const auto b = squashed.forward(w, x);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_NEAR(b[k], (std::tanh(a[k]) + 1.0) / 2.0, 1e-15);
      EXPECT_GE(b[k], 0.0);
      EXPECT_LE(b[k], 1.0);
    }
  }
}

/// Largest |backprop - central difference| over all weights, for random weights and inputs.
double max_gradient_error(const FeedForwardNetwork& net, std::uint64_t seed, double* loss_out) {
  Xoshiro256 rng(seed);
  std::vector<double> w(net.weight_count());
  for (double& v : w) v = rng.uniform(-2.0, 2.0);
  std::vector<double> x(net.input_count()), t(net.output_count());
  for (double& v : x) v = rng.uniform(-1.0, 1.0);
  for (double& v : t) v = rng.uniform(-1.0, 1.0);
  std::vector<double> g;
  *loss_out = net.loss_gradient(w, x, t, g);
  EXPECT_EQ(g.size(), net.weight_count());
  const auto loss = [&](const std::vector<double>& weights) {
    const auto y = net.forward(weights, x);
    double l = 0.0;
    for (std::size_t k = 0; k < y.size(); ++k) l += 0.5 * (y[k] - t[k]) * (y[k] - t[k]);
    return l;
  };
  EXPECT_DOUBLE_EQ(*loss_out, loss(w));
  const double h = 1e-5;
  double worst = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    auto plus = w, minus = w;
    plus[i] += h;
    minus[i] -= h;
    worst = std::max(worst, std::fabs(g[i] - (loss(plus) - loss(minus)) / (2.0 * h)));
  }
  return worst;
}

TEST(FeedForwardNetwork, LossGradientMatchesCentralFiniteDifferences) {
  // Central differences with h = 1e-5 have truncation error ~h^2 |L'''| / 6 and rounding
  // error ~1e-16 |L| / h. Measured here: the largest error over these networks and seeds is
  // about 1e-10; a wrong term in back-propagation gives errors of order 1e-2 and more.
  const std::vector<std::pair<std::vector<std::size_t>, Activation>> nets = {
      {{1, 5, 1}, Activation::linear},
      {{2, 2, 1}, Activation::tanh01},
      {{3, 4, 2}, Activation::tanh01},
      {{3, 4, 3, 2}, Activation::linear},
      {{0, 3, 2}, Activation::tanh01},
  };
  for (const auto& [layers, act] : nets) {
    const FeedForwardNetwork net(layers, act);
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      double loss = 0.0;
      const double err = max_gradient_error(net, seed, &loss);
      EXPECT_LT(err, 1e-8) << "layers " << layers.size() << " seed " << seed;
      EXPECT_GT(loss, 0.0);
    }
  }
}

TEST(FeedForwardNetwork, LossGradientIsZeroAtAnExactFit) {
  const FeedForwardNetwork net({2, 2, 1}, Activation::linear);
  std::vector<double> g = {42.0};
  const auto y = net.forward(kWeights221, kInputs221);
  EXPECT_EQ(net.loss_gradient(kWeights221, kInputs221, y, g), 0.0);
  ASSERT_EQ(g.size(), 9u);
  for (double v : g) EXPECT_EQ(v, 0.0);
}

TEST(FeedForwardNetwork, BadSizesThrow) {
  EXPECT_THROW(FeedForwardNetwork({3}, Activation::linear), std::invalid_argument);
  EXPECT_THROW(FeedForwardNetwork({}, Activation::linear), std::invalid_argument);
  EXPECT_THROW(FeedForwardNetwork({2, 0, 1}, Activation::linear), std::invalid_argument);
  EXPECT_THROW(FeedForwardNetwork({2, 3, 0}, Activation::linear), std::invalid_argument);

  const FeedForwardNetwork net({2, 2, 1}, Activation::linear);
  std::vector<double> g;
  EXPECT_THROW(net.forward(std::vector<double>(8), kInputs221), std::invalid_argument);
  EXPECT_THROW(net.forward(kWeights221, {1.0}), std::invalid_argument);
  EXPECT_THROW(net.loss_gradient(kWeights221, kInputs221, {1.0, 2.0}, g),
               std::invalid_argument);
  EXPECT_THROW(net.loss_gradient(kWeights221, {}, {1.0}, g), std::invalid_argument);
}

TEST(FeedForwardNetwork, ParseActivationAcceptsOnlyTheTwoNames) {
  EXPECT_EQ(parse_activation("tanh01"), Activation::tanh01);
  EXPECT_EQ(parse_activation("linear"), Activation::linear);
  EXPECT_THROW(parse_activation("sigmoid"), std::invalid_argument);
  EXPECT_THROW(parse_activation(""), std::invalid_argument);
}

}  // namespace
}  // namespace imp::policy
