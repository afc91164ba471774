#include "ppos/core/ppo_loss.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ppos::core {

namespace {

// Forward and, with `want_grads`, backward of samples [begin, begin + count): per-sample terms
// into the workspace's [B] vectors and columns, gradient sums into the chunk's buffers.
void loss_chunk(const GaussianPolicy& policy, const Mlp& critic, const LossSettings& settings,
                const Minibatch& batch, Eigen::Index begin, Eigen::Index count, double inv_n,
                bool want_grads, LossWorkspace& ws, LossChunkWorkspace& chunk) {
  const ClipParams& clip = settings.clip;
  const auto obs = batch.obs.middleCols(begin, count);
  const auto actions = batch.actions.middleCols(begin, count);

  // Policy term.
  policy.mean_net().forward_into(obs, ws.mean.middleCols(begin, count), chunk.actor_cache);
  policy.squash(ws.mean.middleCols(begin, count));
  const auto mean = ws.mean.middleCols(begin, count);
  policy.log_prob(mean, actions, chunk.log_prob, chunk.policy);
  ws.log_prob.segment(begin, count) = chunk.log_prob;
  for (Eigen::Index j = 0; j < count; ++j) {
    const Eigen::Index k = begin + j;
    const double r = std::exp(chunk.log_prob(j) - batch.old_log_prob(k));
    const double a = batch.advantages(k);
    ws.ratio(k) = r;
    ws.surrogate(k) = surrogate(clip, r, a);
    // d(-mean surrogate)/d log_prob = -slope * dr/dlog_prob / n, with dr/dlog_prob = r.
    ws.d_log_prob(k) = -surrogate_slope(clip, r, a) * r * inv_n;
    ws.deviation(k) = std::abs(r - 1.0);
  }

  // Value term.
  critic.forward_into(obs, ws.values.middleCols(begin, count), chunk.critic_cache);  // [1 x n]
  chunk.d_values.resize(1, count);
  for (Eigen::Index j = 0; j < count; ++j) {
    const Eigen::Index k = begin + j;
    const double v = ws.values(0, k);
    const double target = batch.returns(k);
    double error = v - target;
    double d_v = 2.0 * error;
    if (settings.value_clip) {
      const double old = batch.old_values(k);
      const double change = v - old;
      // The branch is decided by whether the clamp is active, not by the errors alone: in
      // range, old + (v - old) may round one ulp away from v, and that error must not win (it
      // would take the sample's gradient away).
      if (std::abs(change) > clip.eps) {
        const double v_clipped = old + std::clamp(change, -clip.eps, clip.eps);
        const double error_clipped = v_clipped - target;
        if (error_clipped * error_clipped > error * error) {
          // V_clipped does not depend on V here: no gradient.
          d_v = 0.0;
          error = error_clipped;
        }
      }
    }
    ws.squared_error(k) = error * error;
    chunk.d_values(0, j) = settings.vf_coef * d_v * inv_n;
  }

  if (want_grads) {
    policy.log_prob_backward(mean, actions, ws.d_log_prob.segment(begin, count), chunk.d_mean,
                             chunk.grads.log_std);
    policy.squash_backward(mean, chunk.d_mean);
    policy.mean_net().backward(obs, chunk.actor_cache, chunk.d_mean, chunk.grads.actor);
    critic.backward(obs, chunk.critic_cache, chunk.d_values, chunk.grads.critic);
  }
}

}  // namespace

LossTerms ppo_loss(const GaussianPolicy& policy, const Mlp& critic, const LossSettings& settings,
                   const Minibatch& batch, LossGradients* grads, LossWorkspace& ws,
                   ThreadTeam* team) {
  const Eigen::Index n = batch.obs.cols();
  if (n == 0) throw std::invalid_argument("ppo_loss: empty minibatch");
  if (batch.actions.cols() != n || batch.old_log_prob.size() != n || batch.advantages.size() != n ||
      batch.returns.size() != n || (settings.value_clip && batch.old_values.size() != n)) {
    throw std::invalid_argument("ppo_loss: minibatch fields disagree on the batch size " +
                                std::to_string(n));
  }
  if (batch.obs.rows() != policy.obs_dim() || batch.actions.rows() != policy.act_dim()) {
    throw std::invalid_argument("ppo_loss: minibatch has " + std::to_string(batch.obs.rows()) +
                                " observation and " + std::to_string(batch.actions.rows()) +
                                " action rows, the policy " + std::to_string(policy.obs_dim()) +
                                " and " + std::to_string(policy.act_dim()));
  }
  const double inv_n = 1.0 / static_cast<double>(n);
  const int chunks = static_cast<int>((n + kLossChunkSamples - 1) / kLossChunkSamples);
  ws.mean.resize(policy.act_dim(), n);
  ws.values.resize(1, n);
  ws.log_prob.resize(n);
  ws.ratio.resize(n);
  ws.d_log_prob.resize(n);
  ws.surrogate.resize(n);
  ws.squared_error.resize(n);
  ws.deviation.resize(n);
  if (static_cast<int>(ws.chunks.size()) < chunks) ws.chunks.resize(chunks);

  const auto run_chunk = [&](int c) {
    const Eigen::Index begin = static_cast<Eigen::Index>(c) * kLossChunkSamples;
    const Eigen::Index count = std::min<Eigen::Index>(kLossChunkSamples, n - begin);
    loss_chunk(policy, critic, settings, batch, begin, count, inv_n, grads != nullptr, ws,
               ws.chunks[static_cast<std::size_t>(c)]);
  };
  if (team != nullptr) {
    team->run(chunks, run_chunk);
  } else {
    for (int c = 0; c < chunks; ++c) run_chunk(c);
  }

  // Sums in sample order, and gradients in chunk order: fixed, whoever computed the chunks.
  LossTerms terms;
  double surrogate_sum = 0.0, value_sum = 0.0, clipped = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    surrogate_sum += ws.surrogate(k);
    value_sum += ws.squared_error(k);
    if (ws.deviation(k) > settings.clip.eps) clipped += 1.0;
    terms.max_ratio_deviation = std::max(terms.max_ratio_deviation, ws.deviation(k));
  }
  terms.policy_loss = -surrogate_sum * inv_n;
  terms.clip_fraction = clipped * inv_n;
  terms.approx_kl = (batch.old_log_prob - ws.log_prob).mean();
  terms.entropy = policy.entropy();
  terms.value_loss = value_sum * inv_n;
  terms.total =
      terms.policy_loss + settings.vf_coef * terms.value_loss - settings.ent_coef * terms.entropy;

  if (grads != nullptr) {
    const LossGradients& first = ws.chunks.front().grads;
    grads->actor = first.actor;
    grads->log_std = first.log_std;
    grads->critic = first.critic;
    for (int c = 1; c < chunks; ++c) {
      const LossGradients& g = ws.chunks[static_cast<std::size_t>(c)].grads;
      grads->actor += g.actor;
      grads->log_std += g.log_std;
      grads->critic += g.critic;
    }
    // d entropy / d log_std = 1 for every component.
    grads->log_std.array() -= settings.ent_coef;
  }
  return terms;
}

}  // namespace ppos::core
