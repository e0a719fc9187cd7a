#pragma once
// The paper's network: fully connected feed-forward, bias nodes in the input and hidden
// layers, hidden activation (tanh(v) + 1) / 2 in [0, 1], output activation per use.
//
// Weights are one flat vector, the optimizer's variables. Layout, layer by layer (input ->
// first hidden, ..., last hidden -> output); within a layer, neuron by neuron; for each
// neuron its weights from every unit of the previous layer in order, then its bias weight.
// So layer l with n_in inputs and n_out neurons holds (n_in + 1) * n_out weights.
// A network with 0 inputs is valid: only the bias feeds it (a constant output).

#include <cstddef>
#include <string>
#include <vector>

namespace imp::policy {

enum class Activation {
  tanh01,  ///< (tanh(v) + 1) / 2, in [0, 1]
  linear   ///< v
};

class FeedForwardNetwork {
 public:
  /// `layers` = {inputs, hidden..., outputs} (bias nodes not counted); outputs >= 1.
  /// Throws std::invalid_argument for fewer than 2 layers or a zero-sized hidden/output layer.
  FeedForwardNetwork(std::vector<std::size_t> layers, Activation output_activation);

  std::size_t weight_count() const { return weight_count_; }
  std::size_t input_count() const { return layers_.front(); }
  std::size_t output_count() const { return layers_.back(); }
  const std::vector<std::size_t>& layers() const { return layers_; }
  Activation output_activation() const { return output_activation_; }

  /// outputs = net(weights, inputs). Sizes are checked (std::invalid_argument).
  std::vector<double> forward(const std::vector<double>& weights,
                              const std::vector<double>& inputs) const;
  /// The same into `outputs` (resized to output_count(): no allocation once it has room).
  void forward(const std::vector<double>& weights, const std::vector<double>& inputs,
               std::vector<double>& outputs) const;

  /// Gradient of 0.5 * sum_k (y_k - target_k)^2 with respect to the weights, by
  /// back-propagation (exact). Returns the loss; `gradient` is resized to weight_count().
  double loss_gradient(const std::vector<double>& weights, const std::vector<double>& inputs,
                       const std::vector<double>& target, std::vector<double>& gradient) const;

 private:
  std::vector<std::size_t> layers_;
  Activation output_activation_;
  std::size_t weight_count_ = 0;
};

Activation parse_activation(const std::string& name);  ///< "tanh01" | "linear"

}  // namespace imp::policy
