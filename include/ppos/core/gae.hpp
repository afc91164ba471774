#pragma once
/// @file
/// Generalised advantage estimation, GAE(lambda), over a rollout of several environments.

#include "ppos/core/types.hpp"

namespace ppos::core {

/// Inputs are per-sample vectors in the rollout buffer's order (RolloutBuffer): entry
/// k = t * num_envs + i belongs to step t of environment i; all have steps * num_envs entries.
///
/// - `values`: V(s_t).
/// - `next_values`: V(s_{t+1}) of the observation that followed step t: the final observation
///   of the episode where the episode ended at t, so that a truncated (time-limit) episode
///   bootstraps from it; the current observation at the last step of the rollout.
/// - `terminated`: 1 where the episode ended in a terminal state at t (no bootstrap).
/// - `truncated`: 1 where the episode was cut (time limit, or an interrupted stream) at t.
///
/// delta_t = r_t + gamma * (1 - terminated_t) * V(s_{t+1}) - V(s_t)
/// A_t     = delta_t + gamma * lambda * (1 - terminated_t) * (1 - truncated_t) * A_{t+1}
///
/// Writes the advantages and the value targets (returns = advantages + values), in the same
/// order. Throws std::invalid_argument when the sizes disagree or are not a multiple of
/// num_envs.
void compute_gae(const Eigen::Ref<const Vector>& rewards, const Eigen::Ref<const Vector>& values,
                 const Eigen::Ref<const Vector>& next_values,
                 const Eigen::Ref<const Vector>& terminated,
                 const Eigen::Ref<const Vector>& truncated, int num_envs, double gamma,
                 double lambda, Vector& advantages, Vector& returns);

/// Shifts and scales `x` to mean 0 and standard deviation 1 (population std, plus 1e-8).
void normalize_advantages(Eigen::Ref<Vector> x);

}  // namespace ppos::core
