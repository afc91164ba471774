#pragma once
/// @file
/// The PPO loss of one minibatch and its exact gradient with respect to every parameter.

#include "ppos/core/clip.hpp"
#include "ppos/core/gaussian_policy.hpp"
#include "ppos/core/mlp.hpp"
#include "ppos/core/thread_team.hpp"
#include "ppos/core/types.hpp"

namespace ppos::core {

/// One minibatch of B samples (one per column).
struct Minibatch {
  Matrix obs;           ///< normalised observations [obs_dim x B]
  Matrix actions;       ///< unclipped sampled actions [act_dim x B]
  Vector old_log_prob;  ///< log pi_old(a|s) at collection [B]
  Vector advantages;    ///< [B], normalised already if the learner does so
  Vector returns;       ///< value targets [B]
  Vector old_values;    ///< V_old(s) at collection [B] (used by value clipping)
};

/// Weights of the loss terms.
struct LossSettings {
  ClipParams clip;
  double vf_coef = 0.25;
  double ent_coef = 0.0;
  bool value_clip = false;  ///< clip V to old_values +- clip.eps, take the larger error
};

/// Values of the loss and its diagnostics for one minibatch.
struct LossTerms {
  double total = 0.0;                ///< policy_loss + vf_coef * value_loss - ent_coef * entropy
  double policy_loss = 0.0;          ///< -mean(min(r A, F(r) A))
  double value_loss = 0.0;           ///< mean((V - return)^2)
  double entropy = 0.0;              ///< policy entropy (nats)
  double approx_kl = 0.0;            ///< mean(log pi_old - log pi)
  double clip_fraction = 0.0;        ///< fraction of samples with |r - 1| > eps
  double max_ratio_deviation = 0.0;  ///< largest |r - 1|
};

/// Gradients of LossTerms::total, laid out as the parameters they belong to.
struct LossGradients {
  Vector actor;    ///< GaussianPolicy::mean_net().params() layout
  Vector log_std;  ///< [act_dim]
  Vector critic;   ///< critic.params() layout
};

/// Samples per chunk: ppo_loss() splits a minibatch into chunks of this many samples (the last
/// one shorter), computes each chunk's gradient on its own, possibly on another thread, and
/// adds the chunks' gradients in chunk order. The split depends on nothing else, so a
/// minibatch's gradient has the same bits whatever the number of threads.
constexpr int kLossChunkSamples = 32;

/// Buffers of one chunk.
struct LossChunkWorkspace {
  MlpCache actor_cache, critic_cache;
  PolicyScratch policy;
  Vector log_prob;
  Matrix d_mean, d_values;
  LossGradients grads;  ///< the chunk's gradient sums
};

/// Reusable intermediate buffers (so that steady minibatch sizes allocate nothing).
struct LossWorkspace {
  Matrix mean, values;  ///< [act_dim x B], [1 x B]
  Vector log_prob, ratio, d_log_prob;
  Vector surrogate, squared_error, deviation;  ///< per sample [B]
  std::vector<LossChunkWorkspace> chunks;
};

/// Loss of `batch` for the policy and critic as they are; fills `grads` when given. The
/// chunks (see kLossChunkSamples) run on `team`'s threads when one is given; the result is
/// the same bits either way.
LossTerms ppo_loss(const GaussianPolicy& policy, const Mlp& critic, const LossSettings& settings,
                   const Minibatch& batch, LossGradients* grads, LossWorkspace& workspace,
                   ThreadTeam* team = nullptr);

}  // namespace ppos::core
