#pragma once
/// @file
/// The Adam optimiser over several parameter blocks, global gradient-norm clipping and a
/// linear learning-rate schedule.

#include <vector>

#include "ppos/core/types.hpp"

namespace ppos::core {

/// Adam (Kingma & Ba, 2015) with bias correction, as PyTorch's torch.optim.Adam without
/// weight decay or amsgrad:
///   m <- b1 m + (1-b1) g;  v <- b2 v + (1-b2) g^2;
///   p <- p - lr * (m / (1-b1^t)) / (sqrt(v / (1-b2^t)) + eps).
class Adam {
 public:
  struct Options {
    double beta1 = 0.9;
    double beta2 = 0.999;
    double epsilon = 1e-8;
  };

  Adam() = default;
  /// One moment pair per block; `block_sizes[k]` is the length of parameter block k.
  Adam(const std::vector<int>& block_sizes, Options options);
  explicit Adam(const std::vector<int>& block_sizes) : Adam(block_sizes, Options{}) {}

  /// One step over every block: params[k] -= ... using grads[k] (same sizes as the blocks).
  void step(const std::vector<Vector*>& params, const std::vector<const Vector*>& grads,
            double learning_rate);

  long step_count() const { return t_; }
  const std::vector<Vector>& first_moments() const { return m_; }
  const std::vector<Vector>& second_moments() const { return v_; }
  const Options& options() const { return options_; }
  /// Replaces the optimiser state (checkpoint loading); throws on a size mismatch.
  void set_state(long step_count, std::vector<Vector> m, std::vector<Vector> v);

 private:
  Options options_;
  std::vector<Vector> m_;
  std::vector<Vector> v_;
  long t_ = 0;
};

/// L2 norm of all gradient blocks taken together.
double global_grad_norm(const std::vector<const Vector*>& grads);

/// Scales every block by max_norm / norm when the global norm exceeds max_norm
/// (max_norm <= 0 disables clipping). Returns the norm before clipping.
double clip_grad_norm(const std::vector<Vector*>& grads, double max_norm);

/// lr(k) = initial * (1 - k / total), k = number of updates done, floored at 0.
/// With total <= 0 the rate stays constant.
double linear_decay(double initial, long done_updates, long total_updates);

}  // namespace ppos::core
