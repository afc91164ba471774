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

/// The advantages and value targets of Tianshou 0.3.0's PPOPolicy.process_fn, the paper's
/// trainer, over a batch of whole episodes, each switch one of its behaviours:
/// - `rew_norm`: rewards standardised over the batch before GAE (numpy's population std), the
///   returns after it likewise, and the advantages returns - V(s_t) over the batch (torch's
///   sample std); a std of at most 1e-8 leaves its vector as it is (numpy.isclose(std, 0));
/// - `bootstrap_truncated` false: a truncated step (Gym's TimeLimit done) ends its episode as a
///   terminal one does, with no bootstrap.
/// Its GAE (base.py _episodic_return) takes V(s_t) as np.roll of V(s'), the previous stored
/// step's next value: at an episode's first step the previous episode's last next state. That
/// changes nothing: returns[i] = r_i + gamma (1 - d_i) V(s'_i) + gamma lambda (1 - d_i) A_{i+1},
/// where V(s_t) cancels, and A_{i+1} is multiplied by 0 at an episode's last step, so the value
/// read at the next episode's first step never reaches another step's target (the test
/// compares with a transcription of that code, roll included). With rew_norm false and
/// bootstrap_truncated true this is compute_gae().
struct BatchTargetRules {
  bool rew_norm = false;
  bool bootstrap_truncated = true;
};
void compute_batch_targets(const BatchTargetRules& rules, const Eigen::Ref<const Vector>& rewards,
                           const Eigen::Ref<const Vector>& values,
                           const Eigen::Ref<const Vector>& next_values,
                           const Eigen::Ref<const Vector>& terminated,
                           const Eigen::Ref<const Vector>& truncated, int num_envs, double gamma,
                           double lambda, Vector& advantages, Vector& returns);

/// Shifts and scales `x` to mean 0 and standard deviation 1 (population std, plus 1e-8).
void normalize_advantages(Eigen::Ref<Vector> x);

}  // namespace ppos::core
