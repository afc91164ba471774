#pragma once
/// @file
/// Rollouts of a fixed number of samples from environments that do not step together: the
/// learner's store when several simulators (blocks of environments) step independently.

#include <vector>

#include "ppos/core/rollout_buffer.hpp"
#include "ppos/core/types.hpp"

namespace ppos::core {

/// Per-environment caches ("slots") of a rollout that is complete when it holds exactly
/// target_samples() samples, whichever slots gave them. A block of N environments is N
/// consecutive slots (add_slots()); a block that steps three times as often as another gives
/// three times its share.
///
/// Each cache holds its slot's steps in time order. The first current_steps(slot) of them
/// belong to the rollout being collected; steps added once it is complete (the columns of the
/// message that passes the count beyond the count, and the steps of actions that were pending
/// when it filled) belong to the next rollout. take() moves the current rollout into a
/// one-environment learner batch, slot by slot, each slot's segment cut as truncated at its
/// last step (GAE bootstraps from that step's next observation, as at the end of a fixed-length
/// rollout); the next rollout's steps move to the front of their caches, with the
/// log-probabilities they were stored with (those of the policy that chose them).
///
/// A slot without a step in the current rollout (a block that has not stepped since the last
/// take(), or a dropped one) has a segment of length 0: it contributes nothing and nothing is
/// cut. The cut of take() is of the learner's batch only: the episode goes on in the
/// environment, and its next steps start the slot's next segment.
///
/// Memory: every cache and the batch grow by doubling and then keep their size, so a steady run
/// allocates nothing per step. One stored step is 2 obs_dim + act_dim + 4 doubles; a slot holds
/// at most the steps it gave since the last take() plus one carried over (the agent refuses to
/// act on a complete rollout), so at most target_samples() + 1.
///
/// Not thread-safe: one thread at a time.
class SampleRolloutBuffer {
 public:
  SampleRolloutBuffer() = default;
  /// `initial_steps`: the starting capacity of each slot's cache (a hint; it grows).
  /// Throws std::invalid_argument for target_samples < 1 or initial_steps < 0.
  SampleRolloutBuffer(long target_samples, int obs_dim, int act_dim, int initial_steps);

  /// Adds `count` empty slots; returns the index of the first.
  int add_slots(int count);
  int num_slots() const { return static_cast<int>(caches_.size()); }

  long target_samples() const { return target_; }
  /// Samples of the rollout being collected (all slots together), at most target_samples().
  long current_samples() const { return current_samples_; }
  /// Samples already stored for the rollout after this one.
  long next_samples() const { return next_samples_; }
  /// True when the current rollout holds target_samples() samples.
  bool full() const { return current_samples_ == target_; }

  /// Appends one step of the N slots first_slot .. first_slot + N - 1, N = obs.cols() (the
  /// arguments of RolloutBuffer::add(), column i for slot first_slot + i). Columns go into the
  /// current rollout while it has room, in column order; the others into the next one. Throws
  /// std::invalid_argument for slots out of range or mismatched sizes, std::logic_error when
  /// the next rollout would pass the count too (a caller that never calls take()); in either
  /// case nothing is stored.
  void add(int first_slot, const Matrix& obs, const Matrix& actions, const Vector& log_prob,
           const Vector& rewards, const Vector& terminated, const Vector& truncated,
           const Matrix& next_obs);

  /// A break in the stream of slots first_slot .. first_slot + count - 1 (the session of their
  /// block ended): the last stored step of each (of the current or the next rollout, wherever
  /// it is) is marked truncated, so that GAE neither bootstraps nor runs across the break. A
  /// slot with an empty cache needs nothing: its last step was cut by take().
  void cut(int first_slot, int count);

  /// Empties `batch` (a one-environment RolloutBuffer) and fills it with the current rollout,
  /// slot by slot, each segment in time order and cut as truncated at its last step; the next
  /// rollout's steps become the current ones. Throws std::invalid_argument when `batch` is not
  /// a one-environment buffer.
  void take(RolloutBuffer& batch);

  /// Drops every stored step (a resumed learner starts with empty caches).
  void clear();

  /// The cache of slot `slot` (steps in time order), for tests.
  const RolloutBuffer& cache(int slot) const { return caches_.at(static_cast<std::size_t>(slot)); }
  /// Steps of slot `slot` in the current rollout (the first ones of its cache).
  int current_steps(int slot) const { return current_.at(static_cast<std::size_t>(slot)); }

 private:
  void require_slots(const char* what, int first_slot, long count) const;

  long target_ = 0;
  int obs_dim_ = 0, act_dim_ = 0, initial_steps_ = 0;
  std::vector<RolloutBuffer> caches_;  ///< one environment each
  std::vector<int> current_;           ///< per slot: length of the cache's current-rollout prefix
  long current_samples_ = 0;
  long next_samples_ = 0;
};

}  // namespace ppos::core
