#pragma once
/// @file
/// An online PPO / PPORB / PPOS learner for N environments that step together.

#include <cstdint>

#include "ppos/core/adam.hpp"
#include "ppos/core/binary_io.hpp"
#include "ppos/core/episode_rollout_buffer.hpp"
#include "ppos/core/gaussian_policy.hpp"
#include "ppos/core/mlp.hpp"
#include "ppos/core/ppo_config.hpp"
#include "ppos/core/ppo_loss.hpp"
#include "ppos/core/reward_scaler.hpp"
#include "ppos/core/rng.hpp"
#include "ppos/core/rollout_buffer.hpp"
#include "ppos/core/running_mean_std.hpp"
#include "ppos/core/thread_team.hpp"
#include "ppos/core/types.hpp"

namespace ppos::core {

/// Statistics of one update (means over its minibatches unless said otherwise).
struct UpdateStats {
  long update_index = 0;    ///< 1 for the first update
  long env_steps = 0;       ///< environment steps collected so far (all envs)
  long gradient_steps = 0;  ///< minibatch updates so far, this update's included
  long samples = 0;         ///< transitions in the rollout
  int minibatches = 0;      ///< gradient steps taken
  double policy_loss = 0.0;
  double value_loss = 0.0;
  double entropy = 0.0;  ///< policy entropy after the update (nats)
  double approx_kl = 0.0;
  double clip_fraction = 0.0;        ///< fraction of samples with |r - 1| > eps
  double max_ratio_deviation = 0.0;  ///< largest |r - 1| over the whole update
  double learning_rate = 0.0;        ///< rate used by this update
  double grad_norm = 0.0;            ///< mean global gradient norm before clipping
  double explained_variance = 0.0;   ///< 1 - Var(returns - V) / Var(returns), before the update
};

/// Numerical constants of a learner that are not settings of PpoConfig but change what it does:
/// the normaliser's epsilon changes its actions, the reward scaler's and Adam's its updates.
/// Checkpoints store them (format version 2), so a reloaded learner acts and resumes exactly as
/// the saved one.
struct LearnerConstants {
  double obs_norm_epsilon = 1e-8;      ///< normalised obs = (obs - mean) / sqrt(var + this)
  double reward_scale_epsilon = 1e-8;  ///< scaled reward = r / sqrt(var(return) + this)
  Adam::Options adam;                  ///< beta1, beta2, epsilon

  /// Throws std::invalid_argument naming the first constant out of its range (epsilons > 0,
  /// betas in [0, 1)).
  void validate() const;
};

/// The learner. Use it as a stepping loop:
///
///     agent.reset(obs);                 // first observation of every env
///     loop:
///       const Matrix& a = agent.act();  // actions to send, [act_dim x N]
///       ... step the environments ...
///       agent.observe(rewards, terminated, truncated, next_obs, final_obs);
///       if (agent.ready_to_update()) agent.update();
///
/// Observations are raw (the agent normalises them); actions are mapped into the action
/// bounds; the unclipped samples are what the learner trains on.
class PpoAgent {
 public:
  /// action_low/high: [act_dim] bounds of the environments' action space.
  PpoAgent(const PpoConfig& config, int obs_dim, int act_dim, const Vector& action_low,
           const Vector& action_high, const LearnerConstants& constants = {});

  const PpoConfig& config() const { return config_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  int num_envs() const { return config_.num_envs; }
  double alpha() const { return loss_settings_.clip.alpha; }
  const Vector& action_low() const { return action_low_; }
  const Vector& action_high() const { return action_high_; }

  /// Starts (or restarts) every environment's stream with its first observation,
  /// raw_obs [obs_dim x N]. A pending action is dropped and the last stored step of each
  /// environment is marked truncated, so nothing is bootstrapped across the restart.
  void reset(const Matrix& raw_obs);

  /// Samples the actions for the current observations. Returns the environment actions
  /// [act_dim x N] (within the bounds). Throws std::logic_error before reset() or when the
  /// previous actions have not been answered by observe().
  const Matrix& act();

  /// The outcome of the last act(): rewards, terminated, truncated [N];
  /// raw_next_obs [obs_dim x N], the observation each env is in now (after an automatic
  /// reset); raw_final_obs [obs_dim x N], the last observation of the episode where one ended
  /// (other columns are ignored). Non-finite values throw std::invalid_argument and store
  /// nothing.
  void observe(const Vector& rewards, const Vector& terminated, const Vector& truncated,
               const Matrix& raw_next_obs, const Matrix& raw_final_obs);

  /// True when the rollout holds config().rollout_steps steps; with config().rollout_episodes
  /// > 0, when at least that many episodes have ended since the last update.
  bool ready_to_update() const {
    return by_episodes() ? episodes_.finished_episodes() >= config_.rollout_episodes
                         : buffer_.full();
  }
  /// Runs config().repeat passes of minibatch updates over the stored rollout and clears it.
  /// With rollout_episodes > 0 the rollout is every step of the episodes that have ended (or
  /// were cut by reset()) since the last update, each whole; the steps of episodes still running
  /// stay for a later update. Throws std::logic_error when there is nothing to learn from.
  UpdateStats update();

  /// Threads of update() (the calling one included; 1 at construction). Every number the
  /// learner computes is the same bits for any count: the work is split into pieces fixed by
  /// the data alone (kLossChunkSamples, kValueChunkSamples) and summed in a fixed order. So it
  /// is no setting of PpoConfig: it is not saved, and a checkpoint resumes with any count.
  /// Throws std::invalid_argument for threads < 1.
  void set_update_threads(int threads);
  int update_threads() const { return update_team_.size(); }

  /// Samples per piece of the value recomputation before each pass (see set_update_threads()).
  static constexpr int kValueChunkSamples = 256;

  /// Maps policy outputs [act_dim x B] to environment actions (clip, then scale).
  void to_env_actions(const Matrix& policy_actions, Matrix& env_actions) const;

  /// Changes the step budget (a resumed run may be given a longer one); the learning-rate
  /// schedule follows the new budget from the next update on.
  void set_total_steps(long total_steps);

  long env_steps() const { return env_steps_; }
  /// Minibatch updates (gradient steps) taken so far, over all updates. One Adam step each, so
  /// this is Adam's step count, which every checkpoint format stores.
  long gradient_steps() const { return adam_.step_count(); }
  /// The budget spent so far in config().budget_unit: env_steps() or gradient_steps().
  long budget_used() const;
  /// True once budget_used() >= config().total_steps. With gradient_steps it becomes true in
  /// the update that reaches the budget (the whole update runs).
  bool budget_spent() const { return budget_used() >= config_.total_steps; }
  long updates() const { return updates_; }
  double learning_rate() const { return learning_rate_; }
  /// Steps stored in the current fixed-length rollout (per environment); 0 with
  /// rollout_episodes > 0 (see learnable_samples() and rollout_episodes_ended()).
  int rollout_size() const { return buffer_.size(); }
  /// Samples the next update() would learn from now (all environments together).
  long learnable_samples() const {
    return by_episodes() ? episodes_.finished_steps() : buffer_.num_samples();
  }
  /// With rollout_episodes > 0: episodes ended since the last update (0 otherwise).
  int rollout_episodes_ended() const { return episodes_.finished_episodes(); }
  /// With rollout_episodes > 0: the per-environment caches of the rollout (for tests).
  const EpisodeRolloutBuffer& episode_caches() const { return episodes_; }

  GaussianPolicy& policy() { return policy_; }
  const GaussianPolicy& policy() const { return policy_; }
  Mlp& critic() { return critic_; }
  const Mlp& critic() const { return critic_; }
  ObservationNormalizer& obs_normalizer() { return obs_norm_; }
  const ObservationNormalizer& obs_normalizer() const { return obs_norm_; }
  const RewardScaler& reward_scaler() const { return reward_scaler_; }
  const Adam& optimizer() const { return adam_; }
  const Rng& rng() const { return rng_; }
  const LossSettings& loss_settings() const { return loss_settings_; }
  const LearnerConstants& constants() const { return constants_; }

  /// Writes every part of the learner's state (not the partly collected rollout, nor, with
  /// rollout_episodes, the caches of the episodes in progress), in the
  /// layout of checkpoint format kCheckpointFormatVersion (see checkpoint.hpp).
  void serialize(BinaryWriter& out) const;
  /// Rebuilds a learner from the serialize() output of checkpoint format `format_version` (1:
  /// without the constants, which then take LearnerConstants' defaults, the values that format's
  /// code used); throws std::runtime_error naming the reader's source and the field at fault.
  static PpoAgent deserialize(BinaryReader& in, std::uint32_t format_version);

 private:
  bool by_episodes() const { return config_.rollout_episodes > 0; }
  /// What update() learns from: the fixed-length rollout, or the batch of whole episodes.
  const RolloutBuffer& learner_batch() const { return by_episodes() ? episode_batch_ : buffer_; }
  void compute_advantages(Vector& values, Vector& advantages, Vector& returns);
  /// values [1 x samples] of the critic for obs [obs_dim x samples], in kValueChunkSamples pieces.
  void critic_values(const ConstMatrixRef& obs, Matrix& values);
  void gather(const std::vector<Eigen::Index>& index, std::size_t begin, std::size_t end,
              const Vector& advantages, const Vector& returns, const Vector& values);

  PpoConfig config_;
  int obs_dim_;
  int act_dim_;
  Vector action_low_, action_high_;
  LearnerConstants constants_;
  LossSettings loss_settings_;

  GaussianPolicy policy_;
  Mlp critic_;
  Adam adam_;
  ObservationNormalizer obs_norm_;
  RewardScaler reward_scaler_;
  Rng rng_;
  RolloutBuffer buffer_;           ///< the fixed-length rollout (empty with rollout_episodes)
  EpisodeRolloutBuffer episodes_;  ///< with rollout_episodes: per-env episode caches
  RolloutBuffer episode_batch_;    ///< with rollout_episodes: one env, the finished episodes

  Matrix obs_;  ///< current normalised observations [obs_dim x N]
  bool has_obs_ = false;
  bool pending_ = false;
  Matrix sampled_actions_;  ///< [act_dim x N], unclipped
  Vector sampled_log_prob_;
  Matrix env_actions_;
  MlpCache act_cache_;
  PolicyScratch policy_scratch_;
  Matrix mean_;
  Eigen::ArrayXd half_range_;  ///< (high - low) / 2 [act_dim], for action scaling

  // observe() scratch, [N] or [obs_dim x N]: a step allocates nothing.
  Matrix next_obs_, bootstrap_obs_;
  Vector done_, scaled_rewards_, terminated_, truncated_;

  long env_steps_ = 0;
  long updates_ = 0;
  double learning_rate_;

  // Update scratch space.
  ThreadTeam update_team_;
  std::vector<MlpCache> value_caches_;  ///< one per kValueChunkSamples piece
  Minibatch minibatch_;
  LossWorkspace workspace_;
  LossGradients grads_;
};

}  // namespace ppos::core
