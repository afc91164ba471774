#include "ppos/core/episode_rollout_buffer.hpp"

#include <stdexcept>
#include <string>

namespace ppos::core {

EpisodeRolloutBuffer::EpisodeRolloutBuffer(int num_envs, int obs_dim, int act_dim,
                                           int initial_steps) {
  if (num_envs <= 0 || initial_steps < 0) {
    throw std::invalid_argument("EpisodeRolloutBuffer: " + std::to_string(num_envs) +
                                " environments, initial capacity " + std::to_string(initial_steps));
  }
  caches_.reserve(static_cast<std::size_t>(num_envs));
  for (int i = 0; i < num_envs; ++i) caches_.emplace_back(initial_steps, 1, obs_dim, act_dim);
  finished_length_.assign(static_cast<std::size_t>(num_envs), 0);
}

long EpisodeRolloutBuffer::finished_steps() const {
  long steps = 0;
  for (int length : finished_length_) steps += length;
  return steps;
}

long EpisodeRolloutBuffer::running_steps() const {
  long steps = 0;
  for (std::size_t i = 0; i < caches_.size(); ++i) steps += caches_[i].size() - finished_length_[i];
  return steps;
}

void EpisodeRolloutBuffer::add(const Matrix& obs, const Matrix& actions, const Vector& log_prob,
                               const Vector& rewards, const Vector& terminated,
                               const Vector& truncated, const Matrix& next_obs) {
  const int n = num_envs();
  if (obs.cols() != n) {
    throw std::invalid_argument("EpisodeRolloutBuffer::add: a step of " +
                                std::to_string(obs.cols()) + " environments, expected " +
                                std::to_string(n));
  }
  for (int i = 0; i < n; ++i) {
    RolloutBuffer& cache = caches_[static_cast<std::size_t>(i)];
    cache.append_env_step(obs, actions, log_prob, rewards, terminated, truncated, next_obs, i);
    if (terminated(i) > 0.5 || truncated(i) > 0.5) {
      finished_length_[static_cast<std::size_t>(i)] = cache.size();
      ends_.push_back({i, cache.size()});
      ++finished_episodes_;
    }
  }
}

void EpisodeRolloutBuffer::truncate_last() {
  for (std::size_t i = 0; i < caches_.size(); ++i) {
    RolloutBuffer& cache = caches_[i];
    if (cache.size() == finished_length_[i]) continue;  // no episode in progress
    cache.set_truncated(cache.size() - 1, 0);
    finished_length_[i] = cache.size();
    ends_.push_back({static_cast<int>(i), cache.size()});
  }
}

void EpisodeRolloutBuffer::take_finished(RolloutBuffer& batch) {
  if (batch.num_envs() != 1) {
    throw std::invalid_argument(
        "EpisodeRolloutBuffer::take_finished: the batch must be a "
        "one-environment buffer");
  }
  batch.clear();
  // In the order the episodes ended (environment order within a step), as Tianshou's collector
  // moves each finished episode from its cache into the buffer.
  std::vector<int> start(caches_.size(), 0);
  for (const End& e : ends_) {
    const std::size_t i = static_cast<std::size_t>(e.env);
    batch.append_steps(caches_[i], start[i], e.end - start[i]);
    start[i] = e.end;
  }
  for (std::size_t i = 0; i < caches_.size(); ++i) {
    caches_[i].drop_front(finished_length_[i]);
    finished_length_[i] = 0;
  }
  ends_.clear();
  finished_episodes_ = 0;
}

void EpisodeRolloutBuffer::clear() {
  for (std::size_t i = 0; i < caches_.size(); ++i) {
    caches_[i].clear();
    finished_length_[i] = 0;
  }
  ends_.clear();
  finished_episodes_ = 0;
}

}  // namespace ppos::core
