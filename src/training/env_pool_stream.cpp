#include "ppos/training/env_pool_stream.hpp"

#include <algorithm>
#include <stdexcept>

namespace ppos::training {

EnvPoolStream::EnvPoolStream(envs::EnvPool& pool) : pool_(pool) {
  const std::size_t n = static_cast<std::size_t>(pool_.num_envs());
  const std::size_t d = static_cast<std::size_t>(pool_.obs_dim());
  batch_.obs.resize(n * d);
  batch_.final_obs.assign(n * d, 0.0);
  batch_.reward.assign(n, 0.0);
  batch_.terminated.assign(n, 0);
  batch_.truncated.assign(n, 0);
  batch_.reward_terms.assign(n * static_cast<std::size_t>(pool_.num_reward_terms()), 0.0);
  // Sized here so that the view's pointer stays valid: EnvPool::step keeps the size.
  batch_.episode_parameters.assign(n * static_cast<std::size_t>(pool_.num_episode_parameters()),
                                   0.0);
  view_.session = 1;
  view_.task = pool_.task_reference();  // a task file's path, as the simulator names it
  view_.num_envs = static_cast<std::uint32_t>(n);
  view_.obs_dim = static_cast<std::uint32_t>(d);
  view_.observations = batch_.obs;
  view_.rewards = batch_.reward;
  view_.reward_terms = batch_.reward_terms;
  view_.final_observations = batch_.final_obs;
  view_.terminated = batch_.terminated;
  view_.truncated = batch_.truncated;
  view_.episode_parameters = batch_.episode_parameters;
}

const ObservationView& EnvPoolStream::reset() {
  pool_.reset(batch_.obs.data());
  std::fill(batch_.reward.begin(), batch_.reward.end(), 0.0);
  std::fill(batch_.terminated.begin(), batch_.terminated.end(), 0);
  std::fill(batch_.truncated.begin(), batch_.truncated.end(), 0);
  view_.step = 0;
  view_.is_reset = true;
  return view_;
}

const ObservationView& EnvPoolStream::step(const double* actions) {
  if (actions == nullptr) throw std::invalid_argument("EnvPoolStream::step: no actions");
  pool_.step(actions, batch_);  // [N x act_dim] row-major
  ++view_.step;
  view_.is_reset = false;
  return view_;
}

}  // namespace ppos::training
