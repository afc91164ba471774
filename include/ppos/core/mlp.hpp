#pragma once
/// @file
/// A multilayer perceptron whose parameters live in one flat vector, so that optimisers,
/// gradient clipping and checkpoints treat the whole network as one block.

#include <cstdint>
#include <string>
#include <vector>

#include "ppos/core/rng.hpp"
#include "ppos/core/types.hpp"

namespace ppos::core {

/// Nonlinearity of the hidden layers (the output layer is always linear).
enum class Activation { kRelu, kTanh };

/// Parses "relu" or "tanh"; throws std::invalid_argument naming the text otherwise.
Activation parse_activation(const std::string& name);
std::string to_string(Activation activation);

/// Hidden-layer outputs of one forward pass, kept for backward(), and backward()'s scratch.
/// Reused between calls so that a steady batch size allocates nothing.
struct MlpCache {
  std::vector<Matrix> hidden;  ///< hidden[l]: output of hidden layer l, [size_l x batch]
  Matrix delta, d_in;          ///< backward(): dLoss/d(pre-activation) and dLoss/d(layer input)
  Matrix weight_t;             ///< backward(): the transpose of the layer's weights
};

/// A read-only batch [rows x batch] (a Matrix, a Map or a block of whole columns).
using ConstMatrixRef = Eigen::Ref<const Matrix>;

/// A fully connected network: in -> hidden[0] -> ... -> hidden[k-1] -> out.
///
/// Flat parameter layout, layer by layer: W_l as an `[out_l x in_l]` column-major block, then
/// b_l `[out_l]`. Gradients use the same layout.
class Mlp {
 public:
  Mlp() = default;
  Mlp(int input_size, std::vector<int> hidden_sizes, int output_size, Activation activation);

  int input_size() const { return sizes_.front(); }
  int output_size() const { return sizes_.back(); }
  int num_layers() const { return static_cast<int>(sizes_.size()) - 1; }
  /// Layer widths including input and output: {in, hidden..., out}.
  const std::vector<int>& sizes() const { return sizes_; }
  Activation activation() const { return activation_; }

  /// Orthogonal initialisation: W_l = gains[l] * (a random orthogonal matrix), b_l = 0.
  /// `gains` holds one gain per layer (num_layers() values).
  void init_orthogonal(Rng& rng, const std::vector<double>& gains);

  /// y = f(x) for a batch. x: [input_size x batch]; y: [output_size x batch] (resized).
  /// Keeps in `cache` what backward() needs.
  void forward(const ConstMatrixRef& x, Matrix& y, MlpCache& cache) const;
  /// The same into a block of the right size (a column range of a larger batch, say).
  void forward_into(const ConstMatrixRef& x, Eigen::Ref<Matrix> y, MlpCache& cache) const;

  /// Gradients of a loss through the network for the batch of the last forward(x, y, cache).
  /// dy: dLoss/dy [output_size x batch]. Writes dLoss/dparams, summed over the batch, into
  /// `grad` (sized num_params()) and, when `dx` is given, dLoss/dx [input_size x batch].
  void backward(const ConstMatrixRef& x, MlpCache& cache, const ConstMatrixRef& dy, Vector& grad,
                Matrix* dx = nullptr) const;

  Vector& params() { return params_; }
  const Vector& params() const { return params_; }
  int num_params() const { return static_cast<int>(params_.size()); }
  /// Parameters of a network of these sizes, in 64 bits (checked before building one from a
  /// file's sizes).
  static std::int64_t parameter_count(int input_size, const std::vector<int>& hidden_sizes,
                                      int output_size);
  /// The most parameters a network may have (its offsets are ints).
  static constexpr std::int64_t kMaxParams = 1LL << 30;

  /// View of W_l, [out_l x in_l].
  ConstMatrixMap weight(int layer) const;
  /// View of b_l, [out_l].
  ConstVectorMap bias(int layer) const;

 private:
  MatrixMap weight_mut(int layer);
  VectorMap bias_mut(int layer);

  std::vector<int> sizes_{0, 0};
  std::vector<int> offsets_;  ///< offsets_[l]: start of W_l in params_
  Activation activation_ = Activation::kRelu;
  Vector params_;
};

}  // namespace ppos::core
