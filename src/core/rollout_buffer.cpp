#include "ppos/core/rollout_buffer.hpp"

#include <stdexcept>
#include <string>

namespace ppos::core {

RolloutBuffer::RolloutBuffer(int steps, int num_envs, int obs_dim, int act_dim)
    : steps_(steps),
      num_envs_(num_envs),
      obs_(obs_dim, static_cast<Eigen::Index>(steps) * num_envs),
      next_obs_(obs_dim, static_cast<Eigen::Index>(steps) * num_envs),
      actions_(act_dim, static_cast<Eigen::Index>(steps) * num_envs),
      log_prob_(static_cast<Eigen::Index>(steps) * num_envs),
      rewards_(log_prob_.size()),
      terminated_(log_prob_.size()),
      truncated_(log_prob_.size()) {}

void RolloutBuffer::add(const Matrix& obs, const Matrix& actions, const Vector& log_prob,
                        const Vector& rewards, const Vector& terminated, const Vector& truncated,
                        const Matrix& next_obs) {
  if (full())
    throw std::logic_error("RolloutBuffer::add: buffer is full (" + std::to_string(steps_) +
                           " steps)");
  const Eigen::Index n = num_envs_;
  if (obs.rows() != obs_.rows() || obs.cols() != n || next_obs.rows() != obs_.rows() ||
      next_obs.cols() != n || actions.rows() != actions_.rows() || actions.cols() != n ||
      log_prob.size() != n || rewards.size() != n || terminated.size() != n ||
      truncated.size() != n) {
    throw std::invalid_argument("RolloutBuffer::add: a step of " + std::to_string(n) +
                                " environments has mismatched sizes");
  }
  const Eigen::Index start = static_cast<Eigen::Index>(filled_) * n;
  obs_.middleCols(start, n) = obs;
  next_obs_.middleCols(start, n) = next_obs;
  actions_.middleCols(start, n) = actions;
  log_prob_.segment(start, n) = log_prob;
  rewards_.segment(start, n) = rewards;
  terminated_.segment(start, n) = terminated;
  truncated_.segment(start, n) = truncated;
  ++filled_;
}

void RolloutBuffer::truncate_last() {
  if (filled_ == 0) return;
  const Eigen::Index start = static_cast<Eigen::Index>(filled_ - 1) * num_envs_;
  truncated_.segment(start, num_envs_).setOnes();
}

}  // namespace ppos::core
