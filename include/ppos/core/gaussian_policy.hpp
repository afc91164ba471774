#pragma once
/// @file
/// A diagonal Gaussian policy whose mean is an MLP of the observation and whose log standard
/// deviation is a learned vector that does not depend on the observation.

#include "ppos/core/mlp.hpp"
#include "ppos/core/rng.hpp"
#include "ppos/core/types.hpp"

namespace ppos::core {

/// Scratch space of GaussianPolicy::sample() and log_prob(), kept by the caller so that a
/// steady batch size allocates nothing.
struct PolicyScratch {
  Vector std;              ///< exp(log_std) [act_dim]
  Eigen::ArrayXd inv_std;  ///< exp(-log_std) [act_dim]
  Eigen::ArrayXXd z;       ///< (a - mu) / std [act_dim x batch]
};

/// pi(a|s) = N(a; mu(s), diag(exp(log_std))^2), mu(s) the network's output, or, with a mean
/// bound b, b * tanh(network output) (Tianshou 0.3's ActorProb).
class GaussianPolicy {
 public:
  GaussianPolicy() = default;
  /// `mean_net` maps observations to means; `initial_log_std` fills the log std vector;
  /// `mean_bound` [act_dim], when not empty, squashes the means into (-bound, bound).
  GaussianPolicy(Mlp mean_net, double initial_log_std, Vector mean_bound = Vector());

  int obs_dim() const { return mean_net_.input_size(); }
  int act_dim() const { return mean_net_.output_size(); }

  Mlp& mean_net() { return mean_net_; }
  const Mlp& mean_net() const { return mean_net_; }
  Vector& log_std() { return log_std_; }
  const Vector& log_std() const { return log_std_; }

  /// Means of a batch: obs [obs_dim x batch] -> mean [act_dim x batch].
  void mean(const Matrix& obs, Matrix& mean, MlpCache& cache) const;
  /// The mean bound [act_dim] (empty: the means are the network's outputs).
  const Vector& mean_bound() const { return mean_bound_; }
  /// Network outputs [act_dim x batch] -> means, in place (nothing without a mean bound).
  void squash(Eigen::Ref<Matrix> outputs) const;
  /// Given the squashed means [act_dim x batch] and dLoss/dmean, dLoss/d(network output) in
  /// place: b tanh(z)' = b - mean^2 / b (nothing without a mean bound).
  void squash_backward(const ConstMatrixRef& mean, Eigen::Ref<Matrix> d_mean) const;

  /// actions = mean + exp(log_std) .* noise, noise ~ N(0, I) drawn column by column.
  void sample(const Matrix& mean, Rng& rng, Matrix& actions, PolicyScratch& scratch) const;
  void sample(const Matrix& mean, Rng& rng, Matrix& actions) const;

  /// log pi(a|s) per sample: mean and actions [act_dim x batch] -> log_prob [batch].
  void log_prob(const ConstMatrixRef& mean, const ConstMatrixRef& actions, Vector& log_prob,
                PolicyScratch& scratch) const;
  void log_prob(const ConstMatrixRef& mean, const ConstMatrixRef& actions, Vector& log_prob) const;

  /// Given dLoss/dlog_prob per sample [batch], the gradients with respect to the means
  /// [act_dim x batch] and to log_std [act_dim].
  void log_prob_backward(const ConstMatrixRef& mean, const ConstMatrixRef& actions,
                         const Eigen::Ref<const Vector>& d_log_prob, Matrix& d_mean,
                         Vector& d_log_std) const;

  /// Differential entropy (nats); the same for every state because log std is
  /// state-independent: sum(log_std) + act_dim/2 * (1 + log(2 pi)).
  double entropy() const;

 private:
  Mlp mean_net_;
  Vector log_std_;
  Vector mean_bound_;
};

}  // namespace ppos::core
