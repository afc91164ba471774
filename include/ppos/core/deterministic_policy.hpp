#pragma once
/// @file
/// A self-contained copy of a learner's deterministic policy, for serving actions.

#include <string>
#include <vector>

#include "ppos/core/ppo_agent.hpp"
#include "ppos/core/types.hpp"

namespace ppos::core {

/// The mean action of a trained policy: observation normalisation with frozen statistics,
/// the mean network, and the map into the action bounds. It is a copy, so a service can
/// answer from it while the learner goes on training; its scratch space makes act()
/// allocation-free but not reentrant (use one instance per thread).
class DeterministicPolicy {
 public:
  DeterministicPolicy() = default;
  /// Copies what it needs from `agent` at this moment.
  explicit DeterministicPolicy(const PpoAgent& agent);

  int obs_dim() const { return static_cast<int>(obs_mean_.size()); }
  int act_dim() const { return static_cast<int>(low_.size()); }
  bool empty() const { return obs_mean_.size() == 0; }

  /// action_out[act_dim] = mean action for raw observation obs[obs_size]. Throws
  /// std::invalid_argument, writing nothing, when obs_size != obs_dim() or a value is NaN/Inf.
  void act(const double* obs, int obs_size, double* action_out);

  /// Convenience form of act().
  std::vector<double> act(const std::vector<double>& obs);

  /// The mean actions of `count` observations at once, with one matrix product per layer:
  /// obs [count x obs_dim] row-major (= [obs_dim x count] column-major), actions_out
  /// [count x act_dim]. Each row has the same bits as act() of that observation alone. Throws
  /// std::invalid_argument naming the observation and value, writing nothing, when a value is
  /// NaN/Inf.
  void act_batch(const double* obs, int count, double* actions_out);

  /// As act_batch(), with actions drawn from the policy's Gaussian (noise from `rng`, column by
  /// column as the learner draws its own) instead of its mean: the test episodes of the paper's
  /// trainer, whose policy samples in testing too. The samples are mapped into the bounds as
  /// the learner maps its own (with clip_actions false, not at all).
  void sample_batch(const double* obs, int count, Rng& rng, double* actions_out);

 private:
  /// Normalises obs [count x obs_dim] into x_ and computes the means into mean_.
  void compute_means(const double* obs, int count);
  /// Policy outputs [act_dim x count] -> actions in the bounds; `clip` as clip_actions.
  void to_actions(const Matrix& policy_actions, int count, bool clip, double* actions_out) const;

  Mlp mean_net_;
  Vector mean_bound_;  ///< GaussianPolicy::mean_bound(): empty, or the tanh squash's bound
  Vector std_;         ///< exp(log_std) [act_dim], for sample_batch()
  bool clip_actions_ = true;
  Matrix sampled_;  ///< sample_batch() scratch [act_dim x count]
  bool normalize_ = false;
  double clip_ = 10.0;
  Vector obs_mean_, obs_inv_std_;
  Vector low_, high_, half_range_;
  bool scaling_ = true;
  // act_batch() scratch: normalised observations, means [act_dim x count], the network's cache.
  Matrix x_, mean_;
  MlpCache cache_;
};

}  // namespace ppos::core
