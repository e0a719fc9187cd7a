// FeedForwardNetwork: plain loops over the flat weight vector (layout in network.hpp).
// Scratch buffers are thread_local, so forward() allocates only its result and
// loss_gradient() allocates nothing once the buffers have grown to the largest network used
// on the calling thread.
#include "imp/policy/network.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace imp::policy {
namespace {

double hidden_activation(double v) { return 0.5 * (std::tanh(v) + 1.0); }

double output_value(Activation activation, double v) {
  return activation == Activation::tanh01 ? hidden_activation(v) : v;
}

/// d activation / dv expressed through the activation's value a = (tanh(v) + 1) / 2:
/// (1 - tanh^2) / 2 = 2 a (1 - a).
double hidden_derivative_from_value(double a) { return 2.0 * a * (1.0 - a); }

void check_size(const char* what, std::size_t expected, std::size_t got) {
  if (expected != got) {
    throw std::invalid_argument(std::string("FeedForwardNetwork: expected ") +
                                std::to_string(expected) + " " + what + ", got " +
                                std::to_string(got));
  }
}

/// Per-thread scratch: activations of every layer, back to back (layer l starts at
/// offsets[l]), and the back-propagated deltas in the same layout.
struct Scratch {
  std::vector<double> activations;
  std::vector<double> deltas;
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

}  // namespace

FeedForwardNetwork::FeedForwardNetwork(std::vector<std::size_t> layers,
                                       Activation output_activation)
    : layers_(std::move(layers)), output_activation_(output_activation) {
  if (layers_.size() < 2) {
    throw std::invalid_argument("FeedForwardNetwork: expected at least 2 layers (inputs, "
                                "outputs), got " + std::to_string(layers_.size()));
  }
  for (std::size_t l = 1; l < layers_.size(); ++l) {
    if (layers_[l] == 0) {
      throw std::invalid_argument("FeedForwardNetwork: expected a non-empty layer, got 0 "
                                  "neurons in layer " + std::to_string(l));
    }
    weight_count_ += (layers_[l - 1] + 1) * layers_[l];
  }
}

namespace {

/// Forward pass into `a` (all layers' activations, layer l at offset off[l]); returns the
/// offset of the output layer. `weights` and `inputs` have been size-checked.
std::size_t forward_into(const std::vector<std::size_t>& layers, Activation output_activation,
                         const double* weights, const double* inputs, std::vector<double>& a) {
  std::size_t total = 0;
  for (std::size_t n : layers) total += n;
  if (a.size() < total) a.resize(total);
  for (std::size_t i = 0; i < layers[0]; ++i) a[i] = inputs[i];
  std::size_t in_off = 0;
  std::size_t out_off = layers[0];
  const double* w = weights;
  const std::size_t last = layers.size() - 1;
  for (std::size_t l = 1; l <= last; ++l) {
    const std::size_t n_in = layers[l - 1];
    const std::size_t n_out = layers[l];
    for (std::size_t j = 0; j < n_out; ++j) {
      double v = 0.0;
      for (std::size_t i = 0; i < n_in; ++i) v += w[i] * a[in_off + i];
      v += w[n_in];  // bias weight (bias node = 1)
      w += n_in + 1;
      a[out_off + j] = l == last ? output_value(output_activation, v) : hidden_activation(v);
    }
    in_off = out_off;
    out_off += n_out;
  }
  return in_off;
}

}  // namespace

std::vector<double> FeedForwardNetwork::forward(const std::vector<double>& weights,
                                                const std::vector<double>& inputs) const {
  std::vector<double> outputs;
  forward(weights, inputs, outputs);
  return outputs;
}

void FeedForwardNetwork::forward(const std::vector<double>& weights,
                                 const std::vector<double>& inputs,
                                 std::vector<double>& outputs) const {
  check_size("weights", weight_count_, weights.size());
  check_size("inputs", input_count(), inputs.size());
  auto& a = scratch().activations;
  const std::size_t out = forward_into(layers_, output_activation_, weights.data(),
                                       inputs.data(), a);
  outputs.assign(a.begin() + static_cast<std::ptrdiff_t>(out),
                 a.begin() + static_cast<std::ptrdiff_t>(out + output_count()));
}

double FeedForwardNetwork::loss_gradient(const std::vector<double>& weights,
                                         const std::vector<double>& inputs,
                                         const std::vector<double>& target,
                                         std::vector<double>& gradient) const {
  check_size("weights", weight_count_, weights.size());
  check_size("inputs", input_count(), inputs.size());
  check_size("targets", output_count(), target.size());
  auto& s = scratch();
  auto& a = s.activations;
  const std::size_t out = forward_into(layers_, output_activation_, weights.data(),
                                       inputs.data(), a);
  if (s.deltas.size() < a.size()) s.deltas.resize(a.size());
  auto& d = s.deltas;
  gradient.assign(weight_count_, 0.0);

  // Output layer: delta = dL/dv = (y - t) * f'(v).
  double loss = 0.0;
  for (std::size_t k = 0; k < output_count(); ++k) {
    const double y = a[out + k];
    const double e = y - target[k];
    loss += 0.5 * e * e;
    d[out + k] = output_activation_ == Activation::tanh01 ? e * hidden_derivative_from_value(y)
                                                          : e;
  }

  // Walk the layers backwards. Layer l's weights start at w_off; its inputs at in_off.
  std::size_t w_end = weight_count_;
  std::size_t layer_off = out;  // offset of layer l's activations
  for (std::size_t l = layers_.size() - 1; l >= 1; --l) {
    const std::size_t n_in = layers_[l - 1];
    const std::size_t n_out = layers_[l];
    const std::size_t w_off = w_end - (n_in + 1) * n_out;
    const std::size_t in_off = layer_off - n_in;
    const bool propagate = l > 1;  // the input layer needs no deltas
    if (propagate) {
      for (std::size_t i = 0; i < n_in; ++i) d[in_off + i] = 0.0;
    }
    for (std::size_t j = 0; j < n_out; ++j) {
      const double dj = d[layer_off + j];
      const std::size_t row = w_off + j * (n_in + 1);
      for (std::size_t i = 0; i < n_in; ++i) {
        gradient[row + i] = dj * a[in_off + i];
        if (propagate) d[in_off + i] += weights[row + i] * dj;
      }
      gradient[row + n_in] = dj;
    }
    if (propagate) {
      for (std::size_t i = 0; i < n_in; ++i) {
        d[in_off + i] *= hidden_derivative_from_value(a[in_off + i]);
      }
    }
    w_end = w_off;
    layer_off = in_off;
  }
  return loss;
}

Activation parse_activation(const std::string& name) {
  if (name == "tanh01") return Activation::tanh01;
  if (name == "linear") return Activation::linear;
  throw std::invalid_argument("activation: expected \"tanh01\" or \"linear\", got \"" + name +
                              "\"");
}

}  // namespace imp::policy
