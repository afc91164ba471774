#pragma once
/// @file
/// Scales rewards by the running standard deviation of the discounted return, so that value
/// targets have a similar scale on every task.

#include "ppos/core/running_mean_std.hpp"
#include "ppos/core/types.hpp"

namespace ppos::core {

/// For each environment i, G_i <- gamma * G_i + r_i (reset to 0 when its episode ends); the
/// running variance of G over all environments and steps sets the scale:
/// r_scaled = r / sqrt(var(G) + epsilon). The mean is not subtracted, so the sign of every
/// reward, and thus what the task asks for, is kept.
class RewardScaler {
 public:
  RewardScaler() = default;
  /// enabled = false makes scale() return the reward unchanged.
  RewardScaler(int num_envs, double gamma, bool enabled, double epsilon = 1e-8);

  bool enabled() const { return enabled_; }
  /// Added to the variance of the return before the square root.
  double epsilon() const { return epsilon_; }
  int num_envs() const { return static_cast<int>(returns_.size()); }

  /// Scales one step of all environments in place. `done[i]` (terminated or truncated)
  /// restarts environment i's discounted return after this step. rewards, done: [num_envs].
  void scale(Eigen::Ref<Vector> rewards, const Eigen::Ref<const Vector>& done);

  /// As scale(), for the environments first .. first + n - 1 only (n = rewards.size()): one
  /// step of a block of environments that steps on its own. The running variance takes the n
  /// returns as one batch. Throws std::invalid_argument for environments out of range.
  void scale(int first, Eigen::Ref<Vector> rewards, const Eigen::Ref<const Vector>& done);

  /// Adds `count` environments whose discounted returns start at 0; returns the first's index.
  int add_envs(int count);

  /// Current divisor sqrt(var + epsilon) (1 when disabled).
  double scale_factor() const;

  const RunningMeanStd& stats() const { return stats_; }
  RunningMeanStd& stats() { return stats_; }
  const Vector& discounted_returns() const { return returns_; }
  Vector& discounted_returns() { return returns_; }

 private:
  RunningMeanStd stats_{1};
  Vector returns_;
  double gamma_ = 0.99;
  bool enabled_ = false;
  double epsilon_ = 1e-8;
};

}  // namespace ppos::core
