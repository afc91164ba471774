#include "ppos/core/deterministic_policy.hpp"

#include <cmath>
#include <stdexcept>

namespace ppos::core {

DeterministicPolicy::DeterministicPolicy(const PpoAgent& agent)
    : mean_net_(agent.policy().mean_net()),
      normalize_(agent.obs_normalizer().enabled()),
      clip_(agent.obs_normalizer().clip()),
      obs_mean_(agent.obs_normalizer().stats().mean()),
      low_(agent.action_low()),
      high_(agent.action_high()),
      half_range_(0.5 * (agent.action_high() - agent.action_low()).array()),
      scaling_(agent.config().action_scaling) {
  // Same arithmetic as ObservationNormalizer::normalize(), precomputed once.
  obs_inv_std_ =
      (agent.obs_normalizer().stats().var().array() + agent.obs_normalizer().epsilon()).rsqrt();
}

void DeterministicPolicy::act(const double* obs, int obs_size, double* action_out) {
  if (empty()) throw std::logic_error("DeterministicPolicy: no policy loaded");
  if (obs_size != obs_dim()) {
    throw std::invalid_argument("observation has " + std::to_string(obs_size) +
                                " values, expected " + std::to_string(obs_dim()));
  }
  for (int i = 0; i < obs_size; ++i) {
    if (!std::isfinite(obs[i])) {
      throw std::invalid_argument("observation[" + std::to_string(i) + "] is not finite");
    }
  }
  act_batch(obs, 1, action_out);
}

void DeterministicPolicy::act_batch(const double* obs, int count, double* actions_out) {
  if (empty()) throw std::logic_error("DeterministicPolicy: no policy loaded");
  const int d = obs_dim();
  const ConstMatrixMap raw(obs, d, count);
  if (!raw.allFinite()) {
    for (int j = 0; j < count; ++j)
      for (int i = 0; i < d; ++i)
        if (!std::isfinite(raw(i, j))) {
          throw std::invalid_argument("observation " + std::to_string(j) + ", value [" +
                                      std::to_string(i) + "] is not finite");
        }
  }
  if (normalize_) {
    x_ = ((raw.array().colwise() - obs_mean_.array()).colwise() * obs_inv_std_.array())
             .cwiseMax(-clip_)
             .cwiseMin(clip_);
  } else {
    x_ = raw;
  }
  mean_net_.forward(x_, mean_, cache_);
  MatrixMap actions(actions_out, act_dim(), count);
  if (scaling_) {
    // Same order of operations as PpoAgent::to_env_actions(), so both give equal bits.
    actions = ((mean_.array().cwiseMax(-1.0).cwiseMin(1.0) + 1.0).colwise() * half_range_.array())
                  .colwise() +
              low_.array();
  } else {
    for (int j = 0; j < count; ++j) actions.col(j) = mean_.col(j).cwiseMax(low_).cwiseMin(high_);
  }
}

std::vector<double> DeterministicPolicy::act(const std::vector<double>& obs) {
  std::vector<double> action(static_cast<std::size_t>(act_dim()));
  act(obs.data(), static_cast<int>(obs.size()), action.data());
  return action;
}

}  // namespace ppos::core
