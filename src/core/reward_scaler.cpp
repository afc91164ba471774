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

void RewardScaler::scale(int first, Eigen::Ref<Vector> rewards,
                         const Eigen::Ref<const Vector>& done) {
  const Eigen::Index n = rewards.size();
  if (first < 0 || first + n > returns_.size() || done.size() != n) {
    throw std::invalid_argument("RewardScaler::scale: " + std::to_string(n) + " rewards and " +
                                std::to_string(done.size()) + " done flags from env " +
                                std::to_string(first) + " of " + std::to_string(returns_.size()));
  }
  if (!enabled_) return;
  auto returns = returns_.segment(first, n);
  returns = returns * gamma_ + rewards;
  stats_.update(ConstMatrixMap(returns_.data() + first, 1, n));  // one sample per env
  rewards /= scale_factor();
  returns = (done.array() > 0.5).select(0.0, returns);
}

int RewardScaler::add_envs(int count) {
  if (count < 0) throw std::invalid_argument("RewardScaler::add_envs: negative count");
  const int first = num_envs();
  returns_.conservativeResize(first + count);
  returns_.tail(count).setZero();
  return first;
}

double RewardScaler::scale_factor() const {
  return enabled_ ? std::sqrt(stats_.var()(0) + epsilon_) : 1.0;
}

}  // namespace ppos::core
