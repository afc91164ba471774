#include "ppos/core/online_trainer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ppos::core {

OnlineTrainer::Stream::Stream(int num_envs, int obs_dim, int num_terms)
    : in_progress(num_envs, num_terms),
      obs(obs_dim, num_envs),
      final_obs(obs_dim, num_envs),
      rewards(num_envs),
      terminated(num_envs),
      truncated(num_envs) {}

OnlineTrainer::OnlineTrainer(PpoAgent agent, int num_reward_terms, EpochSchedule schedule)
    : agent_(std::move(agent)), num_terms_(num_reward_terms), schedule_(schedule) {
  if (num_reward_terms < 0)
    throw std::invalid_argument("OnlineTrainer: negative number of reward terms");
  if (schedule_.epochs < 0 || schedule_.steps_per_epoch < 0)
    throw std::invalid_argument("OnlineTrainer: negative epochs or steps per epoch");
  int n = 0;
  for (int b = 0; b < agent_.num_blocks(); ++b) {
    streams_.emplace_back(agent_.block_envs(b), agent_.obs_dim(), num_terms_);
    n = std::max(n, agent_.block_envs(b));
  }
  finished_episodes_.resize(static_cast<std::size_t>(n));
  for (EpisodeSummary& e : finished_episodes_)
    e.reward_terms.reserve(static_cast<std::size_t>(num_terms_));
  last_update_time_ = std::chrono::steady_clock::now();
  last_update_steps_ = agent_.env_steps();
  if (schedule_.per_epoch) {
    if (!schedule_.enabled()) {
      throw std::invalid_argument(
          "OnlineTrainer: per-epoch counting needs epochs or steps per epoch");
    }
    epoch_start_ = agent_.budget_used();  // a resumed run's come from restore_epochs()
  } else {
    last_epoch_ = epoch_now();
  }
  finished_ = run_complete();
  refresh_snapshot();
}

bool OnlineTrainer::run_complete() const {
  if (schedule_.per_epoch) return last_epoch_ >= schedule_.epochs_in(agent_.config().total_steps);
  return agent_.budget_spent();
}

void OnlineTrainer::restore_epochs(long last_epoch, long epoch_start) {
  if (!schedule_.per_epoch) return;
  if (last_epoch < 0 || epoch_start < 0 || epoch_start > agent_.budget_used()) {
    throw std::invalid_argument("OnlineTrainer: epoch " + std::to_string(last_epoch) +
                                " begun at " + std::to_string(epoch_start) +
                                " does not fit a learner that has used " +
                                std::to_string(agent_.budget_used()));
  }
  last_epoch_ = last_epoch;
  epoch_start_ = epoch_start;
  finished_ = run_complete();
}

long OnlineTrainer::epoch_now() const {
  return schedule_.enabled() ? schedule_.epoch_at(agent_.budget_used(), agent_.config().total_steps)
                             : 0;
}

std::shared_ptr<const DeterministicPolicy> OnlineTrainer::policy_snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_;
}

void OnlineTrainer::refresh_snapshot() {
  auto fresh = std::make_shared<const DeterministicPolicy>(agent_);
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  snapshot_ = std::move(fresh);
}

int OnlineTrainer::add_block(int num_envs) {
  const bool first = !agent_.multi_block();
  const int block = agent_.add_block(num_envs);  // validates
  if (first) streams_.clear();                   // block 0 is replaced
  streams_.emplace_back(num_envs, agent_.obs_dim(), num_terms_);
  if (finished_episodes_.size() < static_cast<std::size_t>(num_envs)) {
    finished_episodes_.resize(static_cast<std::size_t>(num_envs));
    for (EpisodeSummary& e : finished_episodes_)
      e.reward_terms.reserve(static_cast<std::size_t>(num_terms_));
  }
  return block;
}

void OnlineTrainer::drop_block(int block) {
  agent_.drop(block);  // validates the index
  streams_[static_cast<std::size_t>(block)].in_progress.clear();
}

const StepOutcome& OnlineTrainer::step(int block, const EnvStepView& view) {
  if (block < 0 || block >= num_blocks()) {
    throw std::out_of_range("OnlineTrainer::step: no block " + std::to_string(block) + " (" +
                            std::to_string(num_blocks()) + " blocks)");
  }
  StepOutcome& out = outcome_;
  out = StepOutcome{};
  out.episodes = finished_episodes_.data();
  if (finished_) {
    out.finished = true;
    return out;
  }
  Stream& stream = streams_[static_cast<std::size_t>(block)];
  const int n = agent_.block_envs(block);
  const int d = agent_.obs_dim();
  if (view.observations == nullptr) throw std::invalid_argument("OnlineTrainer: no observations");
  stream.obs = ConstMatrixMap(view.observations, d, n);
  if (view.is_reset) {
    agent_.reset(block, stream.obs);  // also marks the stored steps as the end of their episodes
    if (!agent_.multi_block()) {
      // The one stream restarts; with blocks, the others go on collecting and the collection
      // rate keeps its clock.
      last_update_time_ = std::chrono::steady_clock::now();
      last_update_steps_ = agent_.env_steps();
    }
    stream.in_progress.clear();
    out.actions = &agent_.act(block);
    stream.act_entropy = agent_.policy().entropy();
    return out;
  }
  if (!agent_.block_pending(block)) {
    // Checked before anything is stored.
    throw std::logic_error("OnlineTrainer::step: block " + std::to_string(block) +
                           (agent_.block_active(block) ? " has no pending actions"
                                                       : " has no stream (dropped or not reset)"));
  }
  if (view.rewards == nullptr || view.terminated == nullptr || view.truncated == nullptr ||
      view.final_observations == nullptr) {
    throw std::invalid_argument(
        "OnlineTrainer: a step needs rewards, flags and final observations");
  }
  if (view.num_episode_parameters < 0) {
    throw std::invalid_argument("OnlineTrainer: negative number of episode parameters");
  }
  const int num_parameters = view.episode_parameters != nullptr ? view.num_episode_parameters : 0;
  Vector& rewards = stream.rewards;
  Vector& terminated = stream.terminated;
  Vector& truncated = stream.truncated;
  rewards = ConstVectorMap(view.rewards, n);
  for (int i = 0; i < n; ++i) {
    terminated(i) = view.terminated[i] ? 1.0 : 0.0;
    truncated(i) = view.truncated[i] ? 1.0 : 0.0;
  }
  stream.final_obs = ConstMatrixMap(view.final_observations, d, n);
  // Of the policy that chose these actions: with blocks it may be older than the current one
  // (an update ran while they were pending).
  const double entropy = stream.act_entropy;
  agent_.observe(block, rewards, terminated, truncated, stream.obs, stream.final_obs);  // checks

  const bool terms = view.reward_terms != nullptr && num_terms_ > 0;
  for (int i = 0; i < n; ++i) {
    stream.in_progress.add(
        i, rewards(i),
        terms ? view.reward_terms + static_cast<std::ptrdiff_t>(i) * num_terms_ : nullptr, entropy);
    if (terminated(i) > 0.5 || truncated(i) > 0.5) {
      EpisodeSummary& e = finished_episodes_[static_cast<std::size_t>(out.num_episodes++)];
      stream.in_progress.end(i, e);
      e.block = block;
      e.env = i;
      e.terminated = terminated(i) > 0.5;
      e.env_steps = agent_.env_steps();
      e.gradient_steps = agent_.gradient_steps();
      // Copied along for the record (the Episode message); a reused slot keeps its capacity.
      const double* row = view.episode_parameters + static_cast<std::ptrdiff_t>(i) * num_parameters;
      e.parameter_values.assign(row, row + num_parameters);
      ++episodes_;
    }
  }

  // An environment-step budget is spent by this step (the rollout so far is learned from); a
  // gradient-step budget by the update that reaches it.
  const bool budget_end = !schedule_.per_epoch && agent_.budget_spent();
  if (agent_.ready_to_update() || (budget_end && agent_.learnable_samples() > 0)) {
    const auto start = std::chrono::steady_clock::now();
    const double collect_seconds = std::chrono::duration<double>(start - last_update_time_).count();
    const long collected = agent_.env_steps() - last_update_steps_;
    last_update_ = agent_.update();
    const auto end = std::chrono::steady_clock::now();
    refresh_snapshot();
    out.update = &last_update_;
    out.steps_per_second = collect_seconds > 0.0 ? collected / collect_seconds : 0.0;
    out.update_seconds = std::chrono::duration<double>(end - start).count();
    last_update_time_ = end;
    last_update_steps_ = agent_.env_steps();
  }
  // An epoch ends when the budget used passes its end (with a gradient-step budget, only at
  // an update); the last one may end with the budget.
  if (schedule_.per_epoch) {
    const long used = agent_.budget_used();
    if (used - epoch_start_ >= schedule_.epoch_length(agent_.config().total_steps)) {
      epoch_start_ = used;
      out.evaluation_due = true;
      out.epoch = ++last_epoch_;
    }
  } else {
    const long epoch = epoch_now();
    if (schedule_.enabled() && epoch > last_epoch_) {
      last_epoch_ = epoch;
      out.evaluation_due = true;
      out.epoch = epoch;
    }
  }
  if (run_complete()) {
    finished_ = true;
    out.finished = true;
    return out;
  }
  out.actions = &agent_.act(block);
  stream.act_entropy = agent_.policy().entropy();
  return out;
}

bool OnlineTrainer::next_step_updates(int block) const {
  if (finished_) return false;
  // The step stores the block's environments' samples; the rollout may be complete then
  // (PpoAgent::next_observe_may_complete()), or an environment-step budget spent (the next step
  // updates with what it has). A gradient-step budget is spent only by an update, which the
  // rollout clause predicts.
  const PpoConfig& c = agent_.config();
  const bool env_budget = c.budget_unit == BudgetUnit::kEnvSteps && !schedule_.per_epoch;
  return agent_.next_observe_may_complete(block) ||
         (env_budget && agent_.env_steps() + agent_.block_envs(block) >= c.total_steps);
}

bool OnlineTrainer::next_step_ends_epoch(int block) const {
  if (finished_ || !schedule_.enabled()) return false;
  // The budget used grows by the block's environment steps (an env-step budget) or by one
  // update's minibatches (a gradient-step budget, only at steps that update).
  if (next_step_updates(block)) return true;
  if (agent_.config().budget_unit != BudgetUnit::kEnvSteps) return false;
  const long next = agent_.budget_used() + agent_.block_envs(block);
  if (schedule_.per_epoch) {
    return next - epoch_start_ >= schedule_.epoch_length(agent_.config().total_steps);
  }
  return schedule_.epoch_at(next, agent_.config().total_steps) > last_epoch_;
}

}  // namespace ppos::core
