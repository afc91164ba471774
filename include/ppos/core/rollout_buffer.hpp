#pragma once
/// @file
/// Storage for one on-policy rollout of N environments over T steps.

#include "ppos/core/types.hpp"

namespace ppos::core {

/// Transitions of `steps` steps of `num_envs` environments. Sample k = t * num_envs + i is step
/// t of environment i; matrices hold one sample per column.
class RolloutBuffer {
 public:
  RolloutBuffer() = default;
  RolloutBuffer(int steps, int num_envs, int obs_dim, int act_dim);

  int capacity() const { return steps_; }  ///< steps per environment
  int size() const { return filled_; }     ///< steps stored so far
  bool full() const { return filled_ == steps_; }
  int num_envs() const { return num_envs_; }
  int num_samples() const { return filled_ * num_envs_; }

  /// Appends one step of all environments. obs, next_obs: [obs_dim x N] (normalised as the
  /// policy saw them; next_obs is the final observation where the episode ended);
  /// actions: [act_dim x N], the unclipped samples; the others [N].
  void add(const Matrix& obs, const Matrix& actions, const Vector& log_prob, const Vector& rewards,
           const Vector& terminated, const Vector& truncated, const Matrix& next_obs);

  /// Marks the last stored step of every environment as truncated, so that GAE neither
  /// bootstraps across nor mixes the episodes on either side of a break in the stream.
  void truncate_last();
  void clear() { filled_ = 0; }

  // Growing use, for buffers of one environment (EpisodeRolloutBuffer's per-environment caches
  // and its learner batch): the capacity at least doubles when it must grow, so a steady run
  // stops allocating once the buffers have taken their size.

  /// Appends column `env` of one step of N environments (the arguments of add()) to this
  /// one-environment buffer, growing it when full.
  void append_env_step(const Matrix& obs, const Matrix& actions, const Vector& log_prob,
                       const Vector& rewards, const Vector& terminated, const Vector& truncated,
                       const Matrix& next_obs, int env);
  /// Appends steps [begin, begin + count) of the one-environment buffer `src` to this one,
  /// growing it when needed.
  void append_steps(const RolloutBuffer& src, int begin, int count);
  /// Removes the first `count` steps of a one-environment buffer; the others move to the front.
  void drop_front(int count);
  /// Sets the truncated flag of stored step t of environment i.
  void set_truncated(int t, int i) { truncated_(static_cast<Eigen::Index>(t) * num_envs_ + i) = 1; }

  /// [obs_dim x steps*N] (only the first num_samples() columns are valid).
  const Matrix& obs() const { return obs_; }
  const Matrix& next_obs() const { return next_obs_; }
  const Matrix& actions() const { return actions_; }
  /// Per-sample scalars [steps*N] in sample order t * N + i (only the first num_samples()
  /// entries are valid), the layout compute_gae() works on.
  const Vector& log_prob() const { return log_prob_; }
  const Vector& rewards() const { return rewards_; }
  const Vector& terminated() const { return terminated_; }
  const Vector& truncated() const { return truncated_; }

 private:
  /// Capacity of at least `steps` steps, keeping the stored ones (at least doubling).
  void reserve(int steps);

  int steps_ = 0;
  int num_envs_ = 0;
  int filled_ = 0;
  Matrix obs_, next_obs_, actions_;
  Vector log_prob_, rewards_, terminated_, truncated_;
};

}  // namespace ppos::core
