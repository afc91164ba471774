#include "ppos/core/deterministic_policy.hpp"

#include <cmath>
#include <stdexcept>

#include "ppos/core/vector_math.hpp"

namespace ppos::core {

DeterministicPolicy::DeterministicPolicy(const PpoAgent& agent)
    : mean_net_(agent.policy().mean_net()),
      normalize_(agent.obs_normalizer().enabled()),
      clip_(agent.obs_normalizer().clip()),
      obs_mean_(agent.obs_normalizer().stats().mean()),
      low_(agent.action_low()),
      high_(agent.action_high()),
      half_range_(0.5 * (agent.action_high() - agent.action_low()).array()),
      scaling_(agent.config().action_scaling),
      layer_out_(static_cast<std::size_t>(mean_net_.num_layers())),
      x_(agent.obs_dim()) {
  // Same arithmetic as ObservationNormalizer::normalize(), precomputed once.
  obs_inv_std_ =
      (agent.obs_normalizer().stats().var().array() + agent.obs_normalizer().epsilon()).rsqrt();
  for (int l = 0; l < mean_net_.num_layers(); ++l) layer_out_[l].resize(mean_net_.sizes()[l + 1]);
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
  const ConstVectorMap raw(obs, obs_size);
  if (normalize_) {
    x_ = ((raw - obs_mean_).array() * obs_inv_std_.array()).cwiseMax(-clip_).cwiseMin(clip_);
  } else {
    x_ = raw;
  }
  const Vector* in = &x_;
  const int last = mean_net_.num_layers() - 1;
  for (int l = 0; l <= last; ++l) {
    Vector& out = layer_out_[l];
    out.noalias() = mean_net_.weight(l) * (*in);
    out += mean_net_.bias(l);
    if (l < last) {
      if (mean_net_.activation() == Activation::kRelu) {
        out = out.cwiseMax(0.0);
      } else {
        tanh_inplace(out.data(), out.size());
      }
    }
    in = &out;
  }
  VectorMap action(action_out, act_dim());
  if (scaling_) {
    // Same order of operations as PpoAgent::to_env_actions(), so both give equal bits.
    action = (in->array().cwiseMax(-1.0).cwiseMin(1.0) + 1.0) * half_range_.array() + low_.array();
  } else {
    action = in->cwiseMax(low_).cwiseMin(high_);
  }
}

std::vector<double> DeterministicPolicy::act(const std::vector<double>& obs) {
  std::vector<double> action(static_cast<std::size_t>(act_dim()));
  act(obs.data(), static_cast<int>(obs.size()), action.data());
  return action;
}

}  // namespace ppos::core
