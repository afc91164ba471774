#pragma once
/// @file
/// The steps of an in-process EnvPool as a stream of core::EnvStepView, what the simulator
/// node publishes in lockstep mode (ppos_sim): ppos_train's source of steps.

#include "ppos/core/online_trainer.hpp"
#include "ppos/envs/env_pool.hpp"

namespace ppos::training {

/// Steps `pool` with the actions it is given and shows each step as an EnvStepView. Seeded as
/// the pool is: the simulator node builds its pool from the same (task, num_envs, num_threads,
/// seed) and resets it once at start, as reset() does, so both give the same steps.
class EnvPoolStream {
 public:
  explicit EnvPoolStream(envs::EnvPool& pool);

  /// Resets every environment (the pool's seeded sequence restarts): the first observations.
  const core::EnvStepView& reset();
  /// Steps every environment with `actions`, [act_dim x N] (the row-major [N x act_dim] array
  /// of OnlineTrainer's actions). Throws what EnvPool::step throws.
  const core::EnvStepView& step(const core::Matrix& actions);

  /// The last step's data (row-major, as EnvPool::step gives them).
  const envs::StepBatch& batch() const { return batch_; }
  envs::EnvPool& pool() { return pool_; }

 private:
  envs::EnvPool& pool_;
  envs::StepBatch batch_;
  core::EnvStepView view_;
};

}  // namespace ppos::training
