#include "ppos/ros/message_conversion.hpp"

#include <cstdint>

namespace ppos::nodes {

Episode to_message(const core::EpisodeSummary& e, const std::vector<std::string>& reward_term_names,
                   const ros::Time& stamp, const std::string& sim) {
  Episode msg;
  msg.header.stamp = stamp;
  msg.sim = sim;
  msg.env = static_cast<std::uint32_t>(e.env);
  msg.episode_return = e.episode_return;
  msg.length = static_cast<std::uint32_t>(e.length);
  msg.terminated = e.terminated;
  msg.env_steps = static_cast<std::uint64_t>(e.env_steps);
  msg.gradient_steps = static_cast<std::uint64_t>(e.gradient_steps);
  msg.reward_term_names = reward_term_names;
  msg.reward_terms = e.reward_terms;
  msg.mean_entropy = e.mean_entropy;
  return msg;
}

UpdateStats to_message(const core::UpdateStats& s, double steps_per_second, double update_seconds,
                       const training::RunTimes& times, const ros::Time& stamp) {
  UpdateStats msg;
  msg.header.stamp = stamp;
  msg.update = static_cast<std::uint64_t>(s.update_index);
  msg.env_steps = static_cast<std::uint64_t>(s.env_steps);
  msg.gradient_steps = static_cast<std::uint64_t>(s.gradient_steps);
  msg.samples = static_cast<std::uint32_t>(s.samples);
  msg.minibatches = static_cast<std::uint32_t>(s.minibatches);
  msg.policy_loss = s.policy_loss;
  msg.value_loss = s.value_loss;
  msg.entropy = s.entropy;
  msg.approx_kl = s.approx_kl;
  msg.clip_fraction = s.clip_fraction;
  msg.max_ratio_deviation = s.max_ratio_deviation;
  msg.learning_rate = s.learning_rate;
  msg.grad_norm = s.grad_norm;
  msg.explained_variance = s.explained_variance;
  msg.steps_per_second = steps_per_second;
  msg.update_seconds = update_seconds;
  msg.simulator_seconds = times.simulator;
  msg.acting_seconds = times.acting;
  msg.updating_seconds = times.updating;
  msg.evaluating_seconds = times.evaluating;
  return msg;
}

Evaluation to_message(const evaluation::EvaluationResult& r, long epoch, long env_steps,
                      long gradient_steps, const ros::Time& stamp) {
  Evaluation msg;
  msg.header.stamp = stamp;
  msg.epoch = static_cast<std::uint32_t>(epoch);
  msg.env_steps = static_cast<std::uint64_t>(env_steps);
  msg.gradient_steps = static_cast<std::uint64_t>(gradient_steps);
  msg.episodes = static_cast<std::uint32_t>(r.returns.size());
  msg.mean_return = r.mean_return;
  msg.std_return = r.std_return;
  msg.mean_length = r.mean_length;
  msg.returns = r.returns;
  return msg;
}

RunInfo run_info_message(const training::TrainingRun& run, const ros::Time& stamp) {
  const core::PpoAgent& agent = run.agent();
  RunInfo msg;
  msg.header.stamp = stamp;
  msg.task = run.settings().task;
  msg.method = core::to_string(agent.config().method);
  msg.alpha = agent.alpha();
  msg.alpha_setting = run.settings().alpha_setting;
  msg.eps = agent.config().eps;
  msg.seed = agent.config().seed;
  msg.total_steps = static_cast<std::uint64_t>(agent.config().total_steps);
  msg.budget_unit = training::budget_unit_name(agent.config());
  msg.env_steps = static_cast<std::uint64_t>(agent.env_steps());
  msg.gradient_steps = static_cast<std::uint64_t>(agent.gradient_steps());
  msg.obs_dim = static_cast<std::uint32_t>(agent.obs_dim());
  msg.act_dim = static_cast<std::uint32_t>(agent.act_dim());
  msg.num_envs = static_cast<std::uint32_t>(agent.num_envs());
  msg.ppos_version = PPOS_VERSION;
  msg.config = agent.config().to_text();
  return msg;
}

}  // namespace ppos::nodes
