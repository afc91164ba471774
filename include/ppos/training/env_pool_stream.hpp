#pragma once
/// @file
/// The steps of an in-process EnvPool as the observation messages a simulator node publishes in
/// lockstep mode (ppos_sim): ppos_train's source of steps for its StreamDriver.

#include "ppos/envs/env_pool.hpp"
#include "ppos/training/stream_driver.hpp"

namespace ppos::training {

/// Steps `pool` with the actions it is given and shows each step as an ObservationView of one
/// session. Seeded as the pool is: the simulator node builds its pool from the same (task,
/// num_envs, num_threads, seed) and resets it once at start, as reset() does, so both give the
/// same steps.
class EnvPoolStream {
 public:
  explicit EnvPoolStream(envs::EnvPool& pool);

  /// Resets every environment (the pool's seeded sequence restarts): the first observations.
  const ObservationView& reset();
  /// Steps every environment with `actions`, the row-major [N x act_dim] array of an answer
  /// (ActionsOut::actions). Throws what EnvPool::step throws.
  const ObservationView& step(const double* actions);

  /// The last step's data (row-major, as EnvPool::step gives them).
  const envs::StepBatch& batch() const { return batch_; }
  envs::EnvPool& pool() { return pool_; }

 private:
  envs::EnvPool& pool_;
  envs::StepBatch batch_;
  ObservationView view_;
};

}  // namespace ppos::training
