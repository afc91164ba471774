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

 private:
  Mlp mean_net_;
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
