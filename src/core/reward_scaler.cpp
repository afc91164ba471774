#include "ppos/core/reward_scaler.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ppos::core {

RewardScaler::RewardScaler(int num_envs, double gamma, bool enabled, double epsilon)
    : returns_(Vector::Zero(num_envs)), gamma_(gamma), enabled_(enabled), epsilon_(epsilon) {}

void RewardScaler::scale(Eigen::Ref<Vector> rewards, const Eigen::Ref<const Vector>& done) {
  if (rewards.size() != returns_.size() || done.size() != returns_.size()) {
    throw std::invalid_argument("RewardScaler::scale: got " + std::to_string(rewards.size()) +
                                " rewards and " + std::to_string(done.size()) + " done flags for " +
                                std::to_string(returns_.size()) + " envs");
  }
  if (!enabled_) return;
  returns_ = returns_ * gamma_ + rewards;
  stats_.update(ConstMatrixMap(returns_.data(), 1, returns_.size()));  // one sample per env
  rewards /= scale_factor();
  returns_ = (done.array() > 0.5).select(0.0, returns_);
}

double RewardScaler::scale_factor() const {
  return enabled_ ? std::sqrt(stats_.var()(0) + epsilon_) : 1.0;
}

}  // namespace ppos::core
