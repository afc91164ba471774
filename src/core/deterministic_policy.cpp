#include "ppos/core/deterministic_policy.hpp"

#include <cmath>
#include <stdexcept>

namespace ppos::core {

DeterministicPolicy::DeterministicPolicy(const PpoAgent& agent)
    : mean_net_(agent.policy().mean_net()),
      mean_bound_(agent.policy().mean_bound()),
      std_(agent.policy().log_std().array().exp()),
      clip_actions_(agent.config().clip_actions),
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

void DeterministicPolicy::compute_means(const double* obs, int count) {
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
  if (mean_bound_.size() != 0) {
    // As GaussianPolicy::squash(), so that the served mean is the learner's.
    mean_ = (mean_.array().tanh().colwise() * mean_bound_.array()).matrix();
  }
}

void DeterministicPolicy::to_actions(const Matrix& policy_actions, int count, bool clip,
                                     double* actions_out) const {
  MatrixMap actions(actions_out, act_dim(), count);
  if (scaling_) {
    // Same order of operations as PpoAgent::to_env_actions(), so both give equal bits.
    actions = ((policy_actions.array().cwiseMax(-1.0).cwiseMin(1.0) + 1.0).colwise() *
               half_range_.array())
                  .colwise() +
              low_.array();
  } else if (clip) {
    for (int j = 0; j < count; ++j)
      actions.col(j) = policy_actions.col(j).cwiseMax(low_).cwiseMin(high_);
  } else {
    actions = policy_actions;
  }
}

void DeterministicPolicy::act_batch(const double* obs, int count, double* actions_out) {
  compute_means(obs, count);
  // The mean action is served to robots: always within the bounds.
  to_actions(mean_, count, /*clip=*/true, actions_out);
}

void DeterministicPolicy::sample_batch(const double* obs, int count, Rng& rng,
                                       double* actions_out) {
  compute_means(obs, count);
  sampled_.resize(mean_.rows(), mean_.cols());
  for (Eigen::Index j = 0; j < mean_.cols(); ++j)
    for (Eigen::Index i = 0; i < mean_.rows(); ++i)
      sampled_(i, j) = mean_(i, j) + std_(i) * rng.normal();
  to_actions(sampled_, count, clip_actions_, actions_out);
}

std::vector<double> DeterministicPolicy::act(const std::vector<double>& obs) {
  std::vector<double> action(static_cast<std::size_t>(act_dim()));
  act(obs.data(), static_cast<int>(obs.size()), action.data());
  return action;
}

}  // namespace ppos::core
