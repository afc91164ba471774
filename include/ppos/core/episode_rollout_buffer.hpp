#pragma once
/// @file
/// Rollouts of whole episodes: per-environment caches of the episodes in progress, as the
/// collector of Tianshou 0.2/0.3 (the paper's trainer) kept them.

#include <vector>

#include "ppos/core/rollout_buffer.hpp"
#include "ppos/core/types.hpp"

namespace ppos::core {

/// Steps of N environments kept per environment until their episode ends. An episode that has
/// ended (terminated or truncated) is "finished": its steps wait for the next learner batch.
/// take_finished() moves every finished episode's steps, whole and in the order the episodes
/// ended (environment order within one step), into one batch and keeps the
/// steps of the episodes still running for a later batch, where they are learned from once
/// their episode ends (with the log-probabilities of the policy that chose them).
///
/// Memory: each cache and the batch grow by doubling and then keep their size, so a steady run
/// allocates nothing per step; they hold at most the steps since the last batch plus the
/// carried-over ones. The paper's HalfCheetah: 16 episodes of 1000 steps per update, held
/// in the caches and copied into the batch: 11 MB of steps, 14 MB of capacity after doubling.
class EpisodeRolloutBuffer {
 public:
  EpisodeRolloutBuffer() = default;
  /// `initial_steps`: the starting capacity of each environment's cache (a hint; it grows).
  EpisodeRolloutBuffer(int num_envs, int obs_dim, int act_dim, int initial_steps);

  int num_envs() const { return static_cast<int>(caches_.size()); }
  /// Episodes that ended (terminated or truncated in the stream) since the last take_finished().
  int finished_episodes() const { return finished_episodes_; }
  /// Steps of the finished episodes and of the cut ones (truncate_last()): what
  /// take_finished() would move into the batch now.
  long finished_steps() const;
  /// Steps of episodes still running, all environments together.
  long running_steps() const;

  /// Appends one step of all environments (the arguments of RolloutBuffer::add()); an
  /// environment whose step is terminated or truncated finishes its episode.
  void add(const Matrix& obs, const Matrix& actions, const Vector& log_prob, const Vector& rewards,
           const Vector& terminated, const Vector& truncated, const Matrix& next_obs);

  /// A break in the stream (a reset): every episode in progress ends here, cut as truncated
  /// (GAE bootstraps from its last next observation). Its steps are learned from in the next
  /// batch like a finished episode's, but a cut episode does not count in finished_episodes():
  /// it did not end.
  void truncate_last();

  /// Empties `batch` (a one-environment RolloutBuffer) and fills it with the steps of every
  /// finished or cut episode in the order they ended (cut ones at their cut), each whole (its
  /// last step terminated or truncated, so that GAE over the batch as one environment is GAE
  /// per episode); the steps of running episodes stay. Resets finished_episodes() to 0.
  void take_finished(RolloutBuffer& batch);

  /// Drops every stored step (a resumed learner starts with empty caches).
  void clear();

  /// The cache of environment i (steps in time order), for tests.
  const RolloutBuffer& cache(int i) const { return caches_[static_cast<std::size_t>(i)]; }

 private:
  std::vector<RolloutBuffer> caches_;  ///< one environment each
  std::vector<int> finished_length_;   ///< per env: length of the cache's finished prefix
  /// Every finished episode not yet taken, in the order it ended: its env and where it ends in
  /// that env's cache.
  struct End {
    int env;
    int end;
  };
  std::vector<End> ends_;
  int finished_episodes_ = 0;
};

}  // namespace ppos::core
