#include "ppos/core/ppo_loss.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ppos::core {

LossTerms ppo_loss(const GaussianPolicy& policy, const Mlp& critic, const LossSettings& settings,
                   const Minibatch& batch, LossGradients* grads, LossWorkspace& ws) {
  const Eigen::Index n = batch.obs.cols();
  if (n == 0) throw std::invalid_argument("ppo_loss: empty minibatch");
  if (batch.actions.cols() != n || batch.old_log_prob.size() != n || batch.advantages.size() != n ||
      batch.returns.size() != n || (settings.value_clip && batch.old_values.size() != n)) {
    throw std::invalid_argument("ppo_loss: minibatch fields disagree on the batch size " +
                                std::to_string(n));
  }
  const double inv_n = 1.0 / static_cast<double>(n);
  const ClipParams& clip = settings.clip;
  LossTerms terms;

  // Policy term.
  policy.mean(batch.obs, ws.mean, ws.actor_cache);
  policy.log_prob(ws.mean, batch.actions, ws.log_prob, ws.policy);
  ws.ratio = (ws.log_prob - batch.old_log_prob).array().exp();
  ws.d_log_prob.resize(n);
  double surrogate_sum = 0.0;
  double clipped = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double r = ws.ratio(k);
    const double a = batch.advantages(k);
    surrogate_sum += surrogate(clip, r, a);
    // d(-mean surrogate)/d log_prob = -slope * dr/dlog_prob / n, with dr/dlog_prob = r.
    ws.d_log_prob(k) = -surrogate_slope(clip, r, a) * r * inv_n;
    const double deviation = std::abs(r - 1.0);
    if (deviation > clip.eps) clipped += 1.0;
    terms.max_ratio_deviation = std::max(terms.max_ratio_deviation, deviation);
  }
  terms.policy_loss = -surrogate_sum * inv_n;
  terms.clip_fraction = clipped * inv_n;
  terms.approx_kl = (batch.old_log_prob - ws.log_prob).mean();
  terms.entropy = policy.entropy();

  // Value term.
  critic.forward(batch.obs, ws.values, ws.critic_cache);  // [1 x n]
  ws.d_values.resize(1, n);
  double value_sum = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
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
    value_sum += error * error;
    ws.d_values(0, k) = settings.vf_coef * d_v * inv_n;
  }
  terms.value_loss = value_sum * inv_n;
  terms.total =
      terms.policy_loss + settings.vf_coef * terms.value_loss - settings.ent_coef * terms.entropy;

  if (grads != nullptr) {
    policy.log_prob_backward(ws.mean, batch.actions, ws.d_log_prob, ws.d_mean, grads->log_std);
    // d entropy / d log_std = 1 for every component.
    grads->log_std.array() -= settings.ent_coef;
    policy.mean_net().backward(batch.obs, ws.actor_cache, ws.d_mean, grads->actor);
    critic.backward(batch.obs, ws.critic_cache, ws.d_values, grads->critic);
  }
  return terms;
}

}  // namespace ppos::core
