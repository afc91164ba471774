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
}

const core::EnvStepView& EnvPoolStream::reset() {
  pool_.reset(batch_.obs.data());
  std::fill(batch_.reward.begin(), batch_.reward.end(), 0.0);
  std::fill(batch_.terminated.begin(), batch_.terminated.end(), 0);
  std::fill(batch_.truncated.begin(), batch_.truncated.end(), 0);
  view_ = core::EnvStepView{};
  view_.is_reset = true;
  view_.observations = batch_.obs.data();
  return view_;
}

const core::EnvStepView& EnvPoolStream::step(const core::Matrix& actions) {
  if (actions.rows() != pool_.act_dim() || actions.cols() != pool_.num_envs()) {
    throw std::invalid_argument(
        "EnvPoolStream::step: actions of " + std::to_string(actions.rows()) + " x " +
        std::to_string(actions.cols()) + ", the pool takes " + std::to_string(pool_.act_dim()) +
        " x " + std::to_string(pool_.num_envs()));
  }
  pool_.step(actions.data(), batch_);  // column-major [act_dim x N]: row-major [N x act_dim]
  view_ = core::EnvStepView{};
  view_.observations = batch_.obs.data();
  view_.rewards = batch_.reward.data();
  view_.terminated = batch_.terminated.data();
  view_.truncated = batch_.truncated.data();
  view_.final_observations = batch_.final_obs.data();
  view_.reward_terms = pool_.num_reward_terms() > 0 ? batch_.reward_terms.data() : nullptr;
  return view_;
}

}  // namespace ppos::training
