#include "ppos/core/online_trainer.hpp"

#include <cmath>
#include <stdexcept>

namespace ppos::core {

OnlineTrainer::OnlineTrainer(PpoAgent agent, int num_reward_terms, EpochSchedule schedule)
    : agent_(std::move(agent)), num_terms_(num_reward_terms), schedule_(schedule) {
  if (num_reward_terms < 0)
    throw std::invalid_argument("OnlineTrainer: negative number of reward terms");
  if (schedule_.epochs < 0 || schedule_.steps_per_epoch < 0)
    throw std::invalid_argument("OnlineTrainer: negative epochs or steps per epoch");
  const int n = agent_.num_envs();
  in_progress_ = EpisodeTracker(n, num_terms_);
  finished_episodes_.resize(static_cast<std::size_t>(n));
  for (EpisodeSummary& e : finished_episodes_)
    e.reward_terms.reserve(static_cast<std::size_t>(num_terms_));
  obs_.resize(agent_.obs_dim(), n);
  final_obs_.resize(agent_.obs_dim(), n);
  rewards_.resize(n);
  terminated_.resize(n);
  truncated_.resize(n);
  last_update_time_ = std::chrono::steady_clock::now();
  last_update_steps_ = agent_.env_steps();
  finished_ = agent_.budget_spent();
  last_epoch_ = epoch_now();
  refresh_snapshot();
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

const StepOutcome& OnlineTrainer::step(const EnvStepView& view) {
  StepOutcome& out = outcome_;
  out = StepOutcome{};
  out.episodes = finished_episodes_.data();
  if (finished_) {
    out.finished = true;
    return out;
  }
  const int n = agent_.num_envs();
  const int d = agent_.obs_dim();
  if (view.observations == nullptr) throw std::invalid_argument("OnlineTrainer: no observations");
  obs_ = ConstMatrixMap(view.observations, d, n);
  if (view.is_reset) {
    agent_.reset(obs_);  // also marks the stored steps as the end of their episodes
    in_progress_.clear();
    last_update_time_ = std::chrono::steady_clock::now();
    last_update_steps_ = agent_.env_steps();
    out.actions = &agent_.act();
    return out;
  }
  if (view.rewards == nullptr || view.terminated == nullptr || view.truncated == nullptr ||
      view.final_observations == nullptr) {
    throw std::invalid_argument(
        "OnlineTrainer: a step needs rewards, flags and final observations");
  }
  rewards_ = ConstVectorMap(view.rewards, n);
  for (int i = 0; i < n; ++i) {
    terminated_(i) = view.terminated[i] ? 1.0 : 0.0;
    truncated_(i) = view.truncated[i] ? 1.0 : 0.0;
  }
  final_obs_ = ConstMatrixMap(view.final_observations, d, n);
  const double entropy = agent_.policy().entropy();  // of the policy that chose these actions
  agent_.observe(rewards_, terminated_, truncated_, obs_, final_obs_);  // validates

  const bool terms = view.reward_terms != nullptr && num_terms_ > 0;
  for (int i = 0; i < n; ++i) {
    in_progress_.add(
        i, rewards_(i),
        terms ? view.reward_terms + static_cast<std::ptrdiff_t>(i) * num_terms_ : nullptr, entropy);
    if (terminated_(i) > 0.5 || truncated_(i) > 0.5) {
      EpisodeSummary& e = finished_episodes_[static_cast<std::size_t>(out.num_episodes++)];
      in_progress_.end(i, e);
      e.env = i;
      e.terminated = terminated_(i) > 0.5;
      e.env_steps = agent_.env_steps();
      e.gradient_steps = agent_.gradient_steps();
      ++episodes_;
    }
  }

  // An environment-step budget is spent by this step (the rollout so far is learned from); a
  // gradient-step budget by the update that reaches it.
  if (agent_.ready_to_update() || (agent_.budget_spent() && agent_.learnable_samples() > 0)) {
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
  const long epoch = epoch_now();
  if (schedule_.enabled() && epoch > last_epoch_) {
    last_epoch_ = epoch;
    out.evaluation_due = true;
    out.epoch = epoch;
  }
  if (agent_.budget_spent()) {
    finished_ = true;
    out.finished = true;
    return out;
  }
  out.actions = &agent_.act();
  return out;
}

bool OnlineTrainer::next_step_updates() const {
  if (finished_) return false;
  // step() stores one transition per env and updates when the buffer is full or the budget
  // is spent (with anything stored; the next step stores something).
  // A gradient-step budget is spent only by an update, which the rollout clause predicts.
  const PpoConfig& c = agent_.config();
  const bool env_budget = c.budget_unit == BudgetUnit::kEnvSteps;
  const bool budget = env_budget && agent_.env_steps() + agent_.num_envs() >= c.total_steps;
  if (c.rollout_episodes > 0) {
    // Conservative: every environment might end an episode in the next step.
    return agent_.rollout_episodes_ended() + agent_.num_envs() >= c.rollout_episodes || budget;
  }
  return agent_.rollout_size() + 1 >= c.rollout_steps || budget;
}

bool OnlineTrainer::next_step_ends_epoch() const {
  if (finished_ || !schedule_.enabled()) return false;
  // The budget used grows by num_envs environment steps (an env-step budget) or by one
  // update's minibatches (a gradient-step budget, only at steps that update).
  if (next_step_updates()) return true;
  if (agent_.config().budget_unit != BudgetUnit::kEnvSteps) return false;
  const long next = agent_.budget_used() + agent_.num_envs();
  return schedule_.epoch_at(next, agent_.config().total_steps) > last_epoch_;
}

}  // namespace ppos::core
