#include "ppos/core/rollout_buffer.hpp"

#include <algorithm>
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

void RolloutBuffer::reserve(int steps) {
  if (steps <= steps_) return;
  const int capacity = std::max(steps, 2 * steps_);
  const Eigen::Index samples = static_cast<Eigen::Index>(capacity) * num_envs_;
  obs_.conservativeResize(Eigen::NoChange, samples);
  next_obs_.conservativeResize(Eigen::NoChange, samples);
  actions_.conservativeResize(Eigen::NoChange, samples);
  log_prob_.conservativeResize(samples);
  rewards_.conservativeResize(samples);
  terminated_.conservativeResize(samples);
  truncated_.conservativeResize(samples);
  steps_ = capacity;
}

void RolloutBuffer::append_env_step(const Matrix& obs, const Matrix& actions,
                                    const Vector& log_prob, const Vector& rewards,
                                    const Vector& terminated, const Vector& truncated,
                                    const Matrix& next_obs, int env) {
  if (num_envs_ != 1)
    throw std::logic_error("RolloutBuffer::append_env_step: not a one-env buffer");
  if (env < 0 || env >= obs.cols() || obs.rows() != obs_.rows() || next_obs.rows() != obs_.rows() ||
      actions.rows() != actions_.rows() || next_obs.cols() != obs.cols() ||
      actions.cols() != obs.cols() || log_prob.size() != obs.cols() ||
      rewards.size() != obs.cols() || terminated.size() != obs.cols() ||
      truncated.size() != obs.cols()) {
    throw std::invalid_argument("RolloutBuffer::append_env_step: environment " +
                                std::to_string(env) + " of a step with mismatched sizes");
  }
  reserve(filled_ + 1);
  const Eigen::Index k = filled_;
  obs_.col(k) = obs.col(env);
  next_obs_.col(k) = next_obs.col(env);
  actions_.col(k) = actions.col(env);
  log_prob_(k) = log_prob(env);
  rewards_(k) = rewards(env);
  terminated_(k) = terminated(env);
  truncated_(k) = truncated(env);
  ++filled_;
}

void RolloutBuffer::append_steps(const RolloutBuffer& src, int begin, int count) {
  if (num_envs_ != 1 || src.num_envs_ != 1 || src.obs_.rows() != obs_.rows() ||
      src.actions_.rows() != actions_.rows() || begin < 0 || count < 0 ||
      begin + count > src.filled_) {
    throw std::invalid_argument("RolloutBuffer::append_steps: steps [" + std::to_string(begin) +
                                ", " + std::to_string(begin + count) +
                                ") of a mismatched or shorter buffer");
  }
  reserve(filled_ + count);
  const Eigen::Index at = filled_;
  obs_.middleCols(at, count) = src.obs_.middleCols(begin, count);
  next_obs_.middleCols(at, count) = src.next_obs_.middleCols(begin, count);
  actions_.middleCols(at, count) = src.actions_.middleCols(begin, count);
  log_prob_.segment(at, count) = src.log_prob_.segment(begin, count);
  rewards_.segment(at, count) = src.rewards_.segment(begin, count);
  terminated_.segment(at, count) = src.terminated_.segment(begin, count);
  truncated_.segment(at, count) = src.truncated_.segment(begin, count);
  filled_ += count;
}

void RolloutBuffer::drop_front(int count) {
  if (num_envs_ != 1 || count < 0 || count > filled_) {
    throw std::invalid_argument("RolloutBuffer::drop_front: cannot drop " + std::to_string(count) +
                                " of " + std::to_string(filled_) + " steps");
  }
  const int rest = filled_ - count;
  if (count > 0 && rest > 0) {
    // Left to right, column by column: each source lies at or after its destination, so no
    // value is overwritten before it is moved (and no temporary is allocated).
    for (int k = 0; k < rest; ++k) {
      obs_.col(k) = obs_.col(count + k);
      next_obs_.col(k) = next_obs_.col(count + k);
      actions_.col(k) = actions_.col(count + k);
      log_prob_(k) = log_prob_(count + k);
      rewards_(k) = rewards_(count + k);
      terminated_(k) = terminated_(count + k);
      truncated_(k) = truncated_(count + k);
    }
  }
  filled_ = rest;
}

}  // namespace ppos::core
