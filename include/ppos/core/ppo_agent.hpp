#pragma once
/// @file
/// An online PPO / PPORB / PPOS learner for N environments that step together, or for several
/// blocks of environments (simulators) that step independently.

#include <cstdint>
#include <deque>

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
#include "ppos/core/sample_rollout_buffer.hpp"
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

/// The learner, fed by blocks of environments. Use it as a stepping loop:
///
///     agent.reset(0, obs);                  // first observation of every env of block 0
///     loop:
///       const Matrix& a = agent.act(0);     // actions to send, [act_dim x N]
///       ... step the environments ...
///       agent.observe(0, rewards, terminated, truncated, next_obs, final_obs);
///       if (agent.ready_to_update()) agent.update();
///
/// Observations are raw (the agent normalises them); actions are mapped into the action
/// bounds; the unclipped samples are what the learner trains on.
///
/// A new learner has one block, 0, of config().num_envs environments that step together
/// (lockstep): its steps fill a RolloutBuffer of rollout_steps x num_envs (sample t * N + i is
/// step t of env i), or with rollout_episodes > 0 the per-environment episode caches. That is
/// the special case of several blocks that step independently (K simulators of N_k
/// environments):
///
///     int a = agent.add_block(4), b = agent.add_block(8);   // replace block 0: a is 0, b 1
///     agent.reset(a, obs_a); send(a, agent.act(a));      // each block in its own time
///     on the answer of block k:
///       agent.observe(k, rewards, terminated, truncated, next_obs, final_obs);
///       if (agent.ready_to_update()) agent.update();     // other blocks may await answers
///       send(k, agent.act(k));
///
/// Added blocks' environments are slots of their own in a SampleRolloutBuffer, a rollout
/// complete when it holds config().rollout_steps x config().num_envs samples, whatever the
/// number of blocks and however fast each steps: the learner's batch is the configured one, and
/// a slow block holds back only its own share. The two stores order the samples differently
/// (the sample buffer lays them out slot by slot), so they are kept apart: a learner of one
/// block learns exactly as it always has, bit for bit. A block can be dropped (drop()) and come
/// back as a new session (reset(block, obs)), and blocks can be added at any time. The first
/// add_block() (before block 0's first reset()) puts the learner in this mode for good; it
/// needs fixed-length rollouts (rollout_episodes 0). Given the order in which the calls arrive,
/// everything is deterministic; another order (another interleaving of the blocks) samples other
/// actions and learns from another batch.
///
/// Not thread-safe: all calls from one thread at a time (a node that answers several simulators
/// holds a mutex around them).
class PpoAgent {
 public:
  /// action_low/high: [act_dim] bounds of the environments' action space.
  PpoAgent(const PpoConfig& config, int obs_dim, int act_dim, const Vector& action_low,
           const Vector& action_high, const LearnerConstants& constants = {});

  const PpoConfig& config() const { return config_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  /// Environments stepped together (config().num_envs). With blocks, the rollout's size is
  /// still rollout_steps x num_envs() samples; the blocks have their own sizes (block_envs()).
  int num_envs() const { return config_.num_envs; }
  double alpha() const { return loss_settings_.clip.alpha; }
  const Vector& action_low() const { return action_low_; }
  const Vector& action_high() const { return action_high_; }

  /// True when the rollout is complete: config().rollout_steps steps of block 0 (lockstep), or
  /// with rollout_episodes > 0 at least that many ended episodes since the last update, or with
  /// added blocks rollout_steps x num_envs samples.
  bool ready_to_update() const {
    if (multi_block()) return samples_.full();
    return by_episodes() ? episodes_.finished_episodes() >= config_.rollout_episodes
                         : buffer_.full();
  }
  /// True if the rollout may be complete once `block`'s next observe() has stored its step:
  /// exactly for fixed-length rollouts, conservatively with rollout_episodes (every environment
  /// might end an episode). The one predicate of "the next step updates".
  bool next_observe_may_complete(int block) const {
    const long n = block_envs(block);
    if (!multi_block() && by_episodes()) {
      return episodes_.finished_episodes() + n >= config_.rollout_episodes;
    }
    return learnable_samples() + n >= static_cast<long>(config_.rollout_steps) * config_.num_envs;
  }
  /// Runs config().repeat passes of minibatch updates over the stored rollout and clears it.
  /// With rollout_episodes > 0 the rollout is every step of the episodes that have ended (or
  /// were cut by reset()) since the last update, each whole; the steps of episodes still running
  /// stay for a later update. With blocks, the rollout is the samples of every slot (see
  /// SampleRolloutBuffer::take()); blocks whose actions await observe() keep them, and their
  /// answers go into the next rollout with the log-probabilities of the policy that chose them.
  /// Throws std::logic_error when there is nothing to learn from.
  UpdateStats update();

  // --- Blocks of environments (see the class comment) ---------------------------------------

  /// Adds a block of `num_envs` environments, with no stream yet (reset(block, obs) starts it);
  /// returns its index (0, 1, ... in the order of the calls: the first replaces the learner's
  /// block 0 of num_envs environments). Its environments take the next slots of the rollout
  /// caches and of the reward scaler's running returns. The first call switches the learner to
  /// the sample-count rollout; the running returns of block 0 are dropped. Throws
  /// std::invalid_argument for num_envs < 1, with rollout_episodes > 0, or when all blocks
  /// together would have more environments than the rollout has samples (one step of every
  /// environment must fit in a rollout); std::logic_error once block 0's stream has started.
  int add_block(int num_envs);
  /// True once add_block() has been called: the blocks share a SampleRolloutBuffer.
  bool multi_block() const { return sample_rollout_; }
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  /// Environments of `block`. Throws std::out_of_range for an unknown block (as every block
  /// call does).
  int block_envs(int block) const { return block_at(block).num_envs; }
  /// Index of the first slot of `block` in sample_caches() (its envs are consecutive slots).
  int block_first_slot(int block) const { return block_at(block).first_slot; }
  /// True while `block` has a stream (reset(block, ...) and no drop(block) since).
  bool block_active(int block) const { return block_at(block).has_obs; }
  /// True while `block`'s actions await observe(block, ...).
  bool block_pending(int block) const { return block_at(block).pending; }

  /// Starts (or restarts: a new session) the stream of `block` with its first observations,
  /// raw_obs [obs_dim x N_block]. A pending action is dropped, the last stored step of each of
  /// its environments is cut as truncated (nothing is bootstrapped across the restart, no
  /// episode mixes two streams) and their running returns restart at 0.
  void reset(int block, const Matrix& raw_obs);
  /// Samples the actions of `block` for its current observations: the environment actions
  /// [act_dim x N_block] (within the bounds), valid until the next act(block). Throws
  /// std::logic_error before reset(block, ...), while its previous actions await
  /// observe(block, ...), or when the rollout is complete (call update()).
  const Matrix& act(int block);
  /// The outcome of `block`'s last act(): rewards, terminated, truncated [N_block];
  /// raw_next_obs [obs_dim x N_block], the observation each env is in now (after an automatic
  /// reset); raw_final_obs [obs_dim x N_block], the last observation of the episode where one
  /// ended (other columns are ignored). Added blocks' columns fill the rollout up to its size in
  /// column order; the rest go into the next rollout. Non-finite values throw
  /// std::invalid_argument and store nothing; std::logic_error when no actions of `block` are
  /// pending.
  void observe(int block, const Vector& rewards, const Vector& terminated, const Vector& truncated,
               const Matrix& raw_next_obs, const Matrix& raw_final_obs);
  /// The stream of `block` ends (a simulator that stopped answering): its last stored steps are
  /// cut as truncated, its pending actions forgotten (an answer to them is refused) and its
  /// running returns restart at 0. reset(block, obs) takes it back as a new session.
  void drop(int block);
  /// With blocks: the per-slot caches of the rollout (for tests and diagnostics).
  const SampleRolloutBuffer& sample_caches() const { return samples_; }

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
  /// Steps stored in block 0's fixed-length rollout (per environment); 0 with
  /// rollout_episodes > 0 or with added blocks (see learnable_samples() and
  /// rollout_episodes_ended()).
  int rollout_size() const { return buffer_.size(); }
  /// Samples the next update() would learn from now (all environments together).
  long learnable_samples() const {
    if (multi_block()) return samples_.current_samples();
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
  /// layout of checkpoint format kCheckpointFormatVersion (see checkpoint.hpp). With blocks the
  /// layout is the same: the blocks, their caches and their running returns are not saved
  /// (the discounted returns are written as num_envs() zeros, what every reset gives them), so
  /// the file resumes a learner in lockstep mode, which may then take any number of blocks, each
  /// starting as a new session.
  void serialize(BinaryWriter& out) const;
  /// Rebuilds a learner from the serialize() output of checkpoint format `format_version` (1:
  /// without the constants, which then take LearnerConstants' defaults, the values that format's
  /// code used); throws std::runtime_error naming the reader's source and the field at fault.
  static PpoAgent deserialize(BinaryReader& in, std::uint32_t format_version);
  /// The largest rollout buffers deserialize() builds (they are not in the file, so a few
  /// bytes could ask for any size): 1 GiB, 50 times Humanoid's under the paper's protocol.
  static constexpr std::int64_t kMaxRestoredRolloutBytes = std::int64_t{1} << 30;

 private:
  bool by_episodes() const { return config_.rollout_episodes > 0; }
  /// What update() learns from: the fixed-length rollout, or the one-environment batch (whole
  /// episodes, or the segments of the blocks' slots).
  const RolloutBuffer& learner_batch() const {
    return by_episodes() || multi_block() ? episode_batch_ : buffer_;
  }

  /// One block of environments that steps together: its stream state and the scratch of its
  /// act() and observe() (sized once, so that interleaved blocks of other sizes allocate
  /// nothing).
  struct Block {
    int num_envs = 0;
    int first_slot = 0;  ///< in samples_ and in the reward scaler
    bool has_obs = false;
    bool pending = false;
    Matrix obs;  ///< current normalised observations [obs_dim x N_block]
    Matrix sampled_actions, env_actions, mean;  ///< sampled_actions: unclipped
    Vector sampled_log_prob;
    MlpCache act_cache;
    PolicyScratch policy_scratch;
    Matrix next_obs, bootstrap_obs;
    Vector done, scaled_rewards, terminated, truncated;
    Block(int num_envs, int first_slot, int obs_dim);
  };
  const Block& block_at(int block) const;
  Block& block_at(int block);
  /// The checks of observe(): nothing is stored when they throw. Fills done [n].
  void check_step(const Vector& rewards, const Vector& terminated, const Vector& truncated,
                  const Matrix& raw_next_obs, const Matrix& raw_final_obs, int n,
                  Vector& done) const;
  /// Updates the normaliser with raw_next_obs and writes the normalised next observations and
  /// the bootstrap ones (the final observation where `done`).
  void normalize_step(const Matrix& raw_next_obs, const Matrix& raw_final_obs, const Vector& done,
                      Matrix& next_obs, Matrix& bootstrap_obs);
  /// Cuts the stream of `b` in its store: its last stored steps are marked truncated and its
  /// running returns restart at 0.
  void cut(const Block& b);
  /// Samples actions for normalised observations `obs` into the given outputs.
  void sample_actions(const Matrix& obs, Matrix& mean, MlpCache& cache, PolicyScratch& scratch,
                      Matrix& sampled, Vector& log_prob, Matrix& env_actions);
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
  RolloutBuffer episode_batch_;    ///< one env: the finished episodes, or the blocks' segments
  SampleRolloutBuffer samples_;    ///< with blocks: per-slot caches of the sample-count rollout
  std::deque<Block> blocks_;       ///< a deque: act(block)'s actions stay valid across add_block()
  bool sample_rollout_ = false;    ///< add_block() was called: the blocks store into samples_
  Eigen::ArrayXd half_range_;      ///< (high - low) / 2 [act_dim], for action scaling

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
