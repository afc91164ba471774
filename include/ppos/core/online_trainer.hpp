#pragma once
/// @file
/// Online training from a stream of batched environment steps: the part of a trainer that
/// does not care whether the steps come from an in-process pool or over ROS.

#include <chrono>
#include <cstdint>
#include <functional>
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
};

/// A finished training episode: its totals (mean_entropy: of the policies that chose its
/// actions), where and when it ended.
struct EpisodeSummary : EpisodeTotals {
  int env = 0;
  bool terminated = false;
  long env_steps = 0;  ///< trainer's step count when it ended
};

/// Drives a PpoAgent from batched steps: tracks episodes, updates when a rollout is full,
/// stops at the step budget and keeps a snapshot of the deterministic policy that other
/// threads may read at any time.
class OnlineTrainer {
 public:
  using EpisodeCallback = std::function<void(const EpisodeSummary&)>;
  using UpdateCallback =
      std::function<void(const UpdateStats&, double steps_per_second, double update_seconds)>;

  /// Takes ownership of `agent`. `num_reward_terms` is the width of EnvStepView::reward_terms.
  OnlineTrainer(PpoAgent agent, int num_reward_terms);

  void on_episode(EpisodeCallback cb) { on_episode_ = std::move(cb); }
  void on_update(UpdateCallback cb) { on_update_ = std::move(cb); }

  /// Consumes one step and returns the actions for it, [act_dim x N] (column i is env i's, so
  /// the data are the row-major [N x act_dim] array to send). Returns nullptr once the step
  /// budget is reached (the last data are still learned from). Throws std::invalid_argument
  /// on bad data, in which case nothing is stored and the trainer can take the next step.
  const Matrix* step(const EnvStepView& view);

  /// True once the budget (config().total_steps in config().budget_unit) is spent and learned
  /// from: PpoAgent::budget_spent().
  bool finished() const { return finished_; }

  /// True if the next step of a continuing stream (not a reset) runs an update or spends the
  /// budget: the one step of a rollout that takes long. A caller that must stay responsive
  /// runs that step on a thread where blocking is harmless.
  bool next_step_updates() const;

  /// The current deterministic policy; safe to call from any thread.
  std::shared_ptr<const DeterministicPolicy> policy_snapshot() const;

  PpoAgent& agent() { return agent_; }
  const PpoAgent& agent() const { return agent_; }
  int num_reward_terms() const { return num_terms_; }
  /// Finished episodes so far.
  long episodes() const { return episodes_; }

 private:
  void refresh_snapshot();

  PpoAgent agent_;
  int num_terms_;
  EpisodeCallback on_episode_;
  UpdateCallback on_update_;
  bool finished_ = false;
  long episodes_ = 0;

  EpisodeTracker in_progress_;  ///< per environment, the episode in progress

  // Scratch, reused every step.
  EpisodeSummary finished_episode_;
  Matrix obs_, final_obs_;
  Vector rewards_, terminated_, truncated_;

  std::chrono::steady_clock::time_point last_update_time_;
  long last_update_steps_ = 0;

  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const DeterministicPolicy> snapshot_;
};

}  // namespace ppos::core
