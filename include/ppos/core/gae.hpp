#pragma once
/// @file
/// Generalised advantage estimation, GAE(lambda), over a rollout of several environments.

#include "ppos/core/types.hpp"

namespace ppos::core {

/// Inputs are `[steps x envs]`: entry (t, i) belongs to step t of environment i.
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
/// Writes the advantages and the value targets (returns = advantages + values).
void compute_gae(const Matrix& rewards, const Matrix& values, const Matrix& next_values,
                 const Matrix& terminated, const Matrix& truncated, double gamma, double lambda,
                 Matrix& advantages, Matrix& returns);

/// Shifts and scales `x` to mean 0 and standard deviation 1 (population std, plus 1e-8).
void normalize_advantages(Eigen::Ref<Vector> x);

}  // namespace ppos::core
