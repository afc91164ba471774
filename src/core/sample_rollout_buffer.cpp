#include "ppos/core/sample_rollout_buffer.hpp"

#include <stdexcept>
#include <string>

namespace ppos::core {

SampleRolloutBuffer::SampleRolloutBuffer(long target_samples, int obs_dim, int act_dim,
                                         int initial_steps)
    : target_(target_samples), obs_dim_(obs_dim), act_dim_(act_dim), initial_steps_(initial_steps) {
  if (target_samples < 1 || initial_steps < 0) {
    throw std::invalid_argument("SampleRolloutBuffer: target of " + std::to_string(target_samples) +
                                " samples, initial capacity " + std::to_string(initial_steps));
  }
}

int SampleRolloutBuffer::add_slots(int count) {
  if (count < 1) {
    throw std::invalid_argument("SampleRolloutBuffer::add_slots: " + std::to_string(count) +
                                " slots");
  }
  const int first = num_slots();
  for (int k = 0; k < count; ++k) caches_.emplace_back(initial_steps_, 1, obs_dim_, act_dim_);
  current_.resize(caches_.size(), 0);
  return first;
}

void SampleRolloutBuffer::require_slots(const char* what, int first_slot, long count) const {
  if (first_slot < 0 || count < 0 || first_slot + count > num_slots()) {
    throw std::invalid_argument(
        std::string("SampleRolloutBuffer::") + what + ": slots " + std::to_string(first_slot) +
        " .. " + std::to_string(first_slot + count - 1) + " of " + std::to_string(num_slots()));
  }
}

void SampleRolloutBuffer::add(int first_slot, const Matrix& obs, const Matrix& actions,
                              const Vector& log_prob, const Vector& rewards,
                              const Vector& terminated, const Vector& truncated,
                              const Matrix& next_obs) {
  const int n = static_cast<int>(obs.cols());
  require_slots("add", first_slot, n);
  if (obs.rows() != obs_dim_ || next_obs.rows() != obs_dim_ || next_obs.cols() != n ||
      actions.rows() != act_dim_ || actions.cols() != n || log_prob.size() != n ||
      rewards.size() != n || terminated.size() != n || truncated.size() != n) {
    throw std::invalid_argument("SampleRolloutBuffer::add: a step of " + std::to_string(n) +
                                " environments has mismatched sizes");
  }
  const long room = target_ - current_samples_;
  if (n - room > target_ - next_samples_) {
    // Only a caller that goes on stepping without taking the full rollout gets here.
    throw std::logic_error("SampleRolloutBuffer::add: the rollout after the complete one would " +
                           std::string("exceed ") + std::to_string(target_) + " samples");
  }
  for (int i = 0; i < n; ++i) {
    const std::size_t s = static_cast<std::size_t>(first_slot + i);
    caches_[s].append_env_step(obs, actions, log_prob, rewards, terminated, truncated, next_obs, i);
    if (i < room) {
      // While the current rollout has room no slot holds steps of the next one, so this step
      // extends the slot's current prefix.
      current_[s] = caches_[s].size();
      ++current_samples_;
    } else {
      ++next_samples_;
    }
  }
}

void SampleRolloutBuffer::cut(int first_slot, int count) {
  require_slots("cut", first_slot, count);
  for (int s = first_slot; s < first_slot + count; ++s) {
    RolloutBuffer& cache = caches_[static_cast<std::size_t>(s)];
    if (cache.size() > 0) cache.set_truncated(cache.size() - 1, 0);
  }
}

void SampleRolloutBuffer::take(RolloutBuffer& batch) {
  if (batch.num_envs() != 1) {
    throw std::invalid_argument(
        "SampleRolloutBuffer::take: the batch must be a one-environment buffer");
  }
  batch.clear();
  for (std::size_t s = 0; s < caches_.size(); ++s) {
    const int length = current_[s];
    if (length == 0) continue;  // no step in this rollout: nothing to learn, nothing to cut
    batch.append_steps(caches_[s], 0, length);
    // The end of the segment, as at the end of a fixed-length rollout: GAE bootstraps from its
    // next observation and does not run on into the next slot's segment.
    batch.set_truncated(batch.size() - 1, 0);
    caches_[s].drop_front(length);
    current_[s] = caches_[s].size();
  }
  current_samples_ = next_samples_;
  next_samples_ = 0;
}

void SampleRolloutBuffer::clear() {
  for (std::size_t s = 0; s < caches_.size(); ++s) {
    caches_[s].clear();
    current_[s] = 0;
  }
  current_samples_ = 0;
  next_samples_ = 0;
}

}  // namespace ppos::core
