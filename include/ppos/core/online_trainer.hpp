#pragma once
/// @file
/// Online training from a stream of batched environment steps: the part of a trainer that
/// does not care whether the steps come from an in-process pool or over ROS.

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/episode_tracker.hpp"
#include "ppos/core/ppo_agent.hpp"

namespace ppos::core {

/// One step of N environments, as a simulator reports it. Arrays are row-major and must stay
/// valid for the duration of OnlineTrainer::step().
struct EnvStepView {
  bool is_reset = false;                       ///< first observations of a (re)started stream
  const double* observations = nullptr;        ///< [N x obs_dim], after automatic resets
  const double* rewards = nullptr;             ///< [N] (ignored when is_reset)
  const std::uint8_t* terminated = nullptr;    ///< [N]
  const std::uint8_t* truncated = nullptr;     ///< [N]
  const double* final_observations = nullptr;  ///< [N x obs_dim], rows valid where done
  const double* reward_terms = nullptr;        ///< [N x num_terms], or nullptr
  /// [N x num_episode_parameters], or nullptr: the randomised parameters of the episode each
  /// step belonged to (the finished episode's where done, as final_observations). Only copied
  /// into the EpisodeSummary of an episode that ends: the learner never reads them.
  const double* episode_parameters = nullptr;
  int num_episode_parameters = 0;  ///< width of episode_parameters' rows (>= 0)
};

/// A finished training episode: its totals (mean_entropy: of the policies that chose its
/// actions), where and when it ended.
struct EpisodeSummary : EpisodeTotals {
  /// The block (simulator) it ran in: OnlineTrainer::add_block()'s index; 0 in lockstep.
  int block = 0;
  int env = 0;  ///< the environment within its block
  bool terminated = false;
  long env_steps = 0;       ///< trainer's environment-step count when it ended
  long gradient_steps = 0;  ///< trainer's gradient-step (minibatch update) count when it ended
  /// The randomised parameters the episode ran with: its row of EnvStepView::episode_parameters
  /// at the step that ended it (empty when the view had none).
  std::vector<double> parameter_values;
};

/// When evaluations fall due: after each epoch of the budget, in the budget's unit
/// (PpoAgent::budget_used()). Either `epochs` epochs over the whole budget, or, when
/// `steps_per_epoch` > 0, epochs of that many units (the paper's protocol: 2,500 gradient steps).
struct EpochSchedule {
  int epochs = 0;            ///< evaluations over the budget (0 and steps_per_epoch 0: none)
  long steps_per_epoch = 0;  ///< > 0: epoch length in the budget's unit; overrides `epochs`
  /// Tianshou's on-policy trainer (the paper's): each epoch counts its own budget from 0 and
  /// ends at the first step that brings it to epoch_length() (what an update overshoots is not
  /// carried into the next epoch), and the run ends after `epochs` epochs, having used at least
  /// total_steps. false: the epochs divide the run's budget (epoch_at()).
  bool per_epoch = false;
  bool enabled() const { return epochs > 0 || steps_per_epoch > 0; }
  /// With per_epoch: an epoch's own budget (steps_per_epoch, else total_steps / epochs).
  long epoch_length(long budget) const {
    return steps_per_epoch > 0 ? steps_per_epoch : (epochs > 0 ? budget / epochs : budget);
  }
  /// Index of the epoch that `used` units of a budget of `budget` fall in (0 before the end of
  /// the first one).
  /// A budget overshot (the last rollout of an env-step budget, a whole update of a
  /// gradient-step one) counts as spent: no epoch beyond the last.
  long epoch_at(long used, long budget) const {
    used = used < budget ? used : budget;
    if (steps_per_epoch > 0) return used / steps_per_epoch;
    return budget > 0 ? used * epochs / budget : 0;
  }
  /// Epochs in a budget of `budget` units (per_epoch: `epochs` when given, as Tianshou's
  /// max_epoch).
  long epochs_in(long budget) const {
    if (per_epoch && epochs > 0) return epochs;
    return steps_per_epoch > 0 ? budget / steps_per_epoch : epochs;
  }
};

/// What one OnlineTrainer::step() did. Points into the trainer's storage, valid until the next
/// step() (reused, so that a step allocates nothing).
struct StepOutcome {
  /// Actions for the step, [act_dim x N] (column i is env i's, so the data are the row-major
  /// [N x act_dim] array to send; N of the block with step(block, view)); nullptr once the
  /// budget is spent.
  const Matrix* actions = nullptr;
  const EpisodeSummary* episodes = nullptr;  ///< the episodes that ended at this step
  int num_episodes = 0;                      ///< how many: episodes[0 .. num_episodes - 1]
  const UpdateStats* update = nullptr;       ///< the update that ran at this step, or nullptr
  double steps_per_second = 0.0;  ///< with `update`: collection rate since the previous update
  double update_seconds = 0.0;    ///< with `update`: wall-clock time of the update itself
  bool evaluation_due = false;    ///< this step ended an epoch of the EpochSchedule
  long epoch = 0;                 ///< with evaluation_due: the epoch that ended (1 for the first)
  bool finished = false;          ///< the budget is spent (actions is nullptr)

  const EpisodeSummary* begin() const { return episodes; }
  const EpisodeSummary* end() const { return episodes + num_episodes; }
};

/// Drives a PpoAgent from batched steps: tracks episodes, updates when a rollout is full,
/// says when an epoch ends, stops at the budget and keeps a snapshot of the deterministic
/// policy that other threads may read at any time. It does nothing else: what to do with an
/// episode, an update or an epoch's end is the caller's (training::TrainingRun), told by the
/// StepOutcome that step() returns.
class OnlineTrainer {
 public:
  /// Takes ownership of `agent`. `num_reward_terms` is the width of EnvStepView::reward_terms.
  /// `schedule`: when StepOutcome::evaluation_due is set (default: never).
  OnlineTrainer(PpoAgent agent, int num_reward_terms, EpochSchedule schedule = {});

  // --- Blocks of environments (see PpoAgent): block 0 in lockstep, or the blocks added -------
  //
  // All calls from one thread at a time: a node that answers several simulators holds one
  // mutex around step(), add_block() and drop_block(). The outcome of a step (its actions,
  // episodes, update) is valid until the next step of any block.

  /// Consumes one step of `block` and says what happened: the actions for it, [act_dim x
  /// N_block] (nullptr once the budget is spent; the last data are still learned from), the
  /// episodes that ended (carrying `block`), the update that ran. A reset view starts a new
  /// session of the block (its episodes in progress are cut, not reported). With added blocks
  /// the rollout is complete at rollout_steps x num_envs samples of all blocks together (then
  /// this step updates, while other blocks may await their actions). Throws
  /// std::out_of_range for an unknown block, std::logic_error for a step of a block that has no
  /// stream or no pending actions (dropped), std::invalid_argument on bad data; in each case
  /// nothing is stored and the trainer can take the next step. The outcome is valid until the
  /// next call.
  const StepOutcome& step(int block, const EnvStepView& view);
  /// Adds a block of `num_envs` environments (PpoAgent::add_block(); the first call replaces
  /// block 0 and puts the trainer in block mode); returns its index. Its stream starts with a
  /// step(block, view) whose view.is_reset is set. Throws what PpoAgent::add_block() throws.
  int add_block(int num_envs);
  /// The block's stream ends (its simulator stopped answering): its episodes in progress are
  /// cut as truncated for the learner and not reported, and its pending actions forgotten. A
  /// later step(block, reset view) takes it back as a new session.
  void drop_block(int block);
  int num_blocks() const { return agent_.num_blocks(); }

  /// True once the budget has been collected and learned from (PpoAgent::budget_spent()).
  bool finished() const { return finished_; }

  /// True if the next step of `block`'s continuing stream (not a reset) may run an update or
  /// spend the budget: the one step of a rollout that takes long. A caller that must stay
  /// responsive runs that step on a thread where blocking is harmless.
  bool next_step_updates(int block) const;
  /// True if the next step of `block`'s continuing stream may end an epoch (evaluation_due).
  bool next_step_ends_epoch(int block) const;

  const EpochSchedule& schedule() const { return schedule_; }
  /// Index of the last epoch that ended (0 before the first).
  long last_epoch() const { return last_epoch_; }
  /// With EpochSchedule::per_epoch: the budget used when the current epoch began.
  long epoch_start() const { return epoch_start_; }
  /// With EpochSchedule::per_epoch, a resumed run's epoch count and the budget used when its
  /// current epoch began (a checkpoint's; they cannot be told from the budget used alone).
  /// Throws std::invalid_argument for values the learner's budget cannot have reached.
  void restore_epochs(long last_epoch, long epoch_start);

  /// The current deterministic policy; safe to call from any thread.
  std::shared_ptr<const DeterministicPolicy> policy_snapshot() const;

  PpoAgent& agent() { return agent_; }
  const PpoAgent& agent() const { return agent_; }
  int num_reward_terms() const { return num_terms_; }
  /// Finished episodes so far.
  long episodes() const { return episodes_; }

 private:
  void refresh_snapshot();

  /// One block's stream of steps: its episodes in progress and the step's data as the agent
  /// takes them (sized once: a step allocates nothing).
  struct Stream {
    EpisodeTracker in_progress;  ///< per environment, the episode in progress
    Matrix obs, final_obs;
    Vector rewards, terminated, truncated;
    /// Entropy of the policy that chose its pending actions (with added blocks an update may
    /// have run since).
    double act_entropy = 0.0;
    Stream() = default;
    Stream(int num_envs, int obs_dim, int num_terms);
  };

  long epoch_now() const;

  PpoAgent agent_;
  int num_terms_;
  EpochSchedule schedule_;
  long last_epoch_ = 0;
  long epoch_start_ = 0;  ///< per_epoch: budget used when the current epoch began
  /// True once the run's end is reached: the budget spent, or (per_epoch) every epoch run.
  bool run_complete() const;
  bool finished_ = false;
  long episodes_ = 0;

  std::deque<Stream> streams_;  ///< one per block of the agent

  // Reused every step: the outcome, its episodes (one slot per environment of the largest
  // stream, each keeping its reward_terms capacity) and its update statistics.
  StepOutcome outcome_;
  std::vector<EpisodeSummary> finished_episodes_;
  UpdateStats last_update_;

  std::chrono::steady_clock::time_point last_update_time_;
  long last_update_steps_ = 0;

  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const DeterministicPolicy> snapshot_;
};

}  // namespace ppos::core
