#include "ppos/ros/message_conversion.hpp"

#include <cstdint>

#include "ppos/ros/run_bag_topics.hpp"

namespace ppos::nodes {

Episode to_message(const core::EpisodeSummary& e, const std::vector<std::string>& reward_term_names,
                   const ros::Time& stamp, const std::string& sim,
                   const std::vector<std::string>& parameter_names) {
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
  // Empty for a task that randomises nothing: the names only with values to name.
  if (!e.parameter_values.empty()) msg.parameter_names = parameter_names;
  msg.parameter_values = e.parameter_values;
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
  msg.test_policy = evaluation::to_string(run.settings().test_policy);
  msg.test_episodes = static_cast<std::uint32_t>(run.evaluator() ? run.evaluator()->episodes() : 0);
  return msg;
}

RunMessages run_messages(const training::StreamDriver& driver, const training::StepReport& report,
                         const ros::Time& stamp) {
  RunMessages out;
  if (report.num_episodes > 0) {
    const training::SimulatorInfo& info = driver.simulator_info(report.sim);
    const std::string& sim = driver.simulator_name(report.sim);
    out.episodes.reserve(static_cast<std::size_t>(report.num_episodes));
    for (const core::EpisodeSummary& e : report) {
      out.episodes.push_back(
          to_message(e, info.reward_term_names, stamp, sim, info.parameter_names));
    }
  }
  if (report.update) {
    out.update = to_message(*report.update, report.steps_per_second, report.update_seconds,
                            report.times, stamp);
  }
  for (const training::EvaluationReport& e : report.evaluations) {
    out.evaluations.push_back(to_message(e.result, e.epoch, e.env_steps, e.gradient_steps, stamp));
  }
  return out;
}

training::SimulatorInfo to_info(const EnvInfo::Response& e) {
  training::SimulatorInfo info;
  info.node = e.node;
  info.task = e.task;
  info.obs_dim = static_cast<int>(e.obs_dim);
  info.act_dim = static_cast<int>(e.act_dim);
  info.num_envs = static_cast<int>(e.num_envs);
  info.action_low = e.action_low;
  info.action_high = e.action_high;
  info.reward_term_names = e.reward_term_names;
  info.task_options = e.task_options;
  info.parameter_names = e.parameter_names;
  return info;
}

EnvObservation to_message(const ObservationFields& f, const envs::StepBatch& batch,
                          const std::vector<std::string>& reward_term_names, const ros::Time& stamp,
                          const std::vector<std::string>& parameter_names) {
  EnvObservation msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = f.frame_id;
  msg.session = f.session;
  msg.step = f.step;
  msg.is_reset = f.is_reset;
  msg.task = f.task;
  msg.num_envs = static_cast<std::uint32_t>(f.num_envs);
  msg.obs_dim = static_cast<std::uint32_t>(f.obs_dim);
  msg.observations = batch.obs;
  msg.rewards = batch.reward;
  msg.reward_term_names = reward_term_names;
  msg.reward_terms = batch.reward_terms;
  msg.terminated = batch.terminated;
  msg.truncated = batch.truncated;
  msg.final_observations = batch.final_obs;
  msg.parameter_names = parameter_names;
  if (!f.is_reset) msg.episode_parameters = batch.episode_parameters;
  msg.actions_from = f.actions_from;
  return msg;
}

training::ObservationView to_view(const EnvObservation& msg, const std::string& publisher,
                                  std::int64_t received_ns) {
  training::ObservationView v;
  v.publisher = publisher;
  v.actions_from = msg.actions_from;
  v.session = msg.session;
  v.step = msg.step;
  v.is_reset = msg.is_reset;
  v.task = msg.task;
  v.num_envs = msg.num_envs;
  v.obs_dim = msg.obs_dim;
  v.observations = msg.observations;
  v.rewards = msg.rewards;
  v.reward_terms = msg.reward_terms;
  v.final_observations = msg.final_observations;
  v.terminated = msg.terminated;
  v.truncated = msg.truncated;
  v.episode_parameters = msg.episode_parameters;
  v.received_ns = received_ns;
  return v;
}

EnvAction to_message(const training::ActionsOut& a, const ros::Time& stamp) {
  EnvAction msg;
  msg.header.stamp = stamp;
  msg.session = a.session;
  msg.step = a.step;
  msg.num_envs = static_cast<std::uint32_t>(a.num_envs);
  msg.act_dim = static_cast<std::uint32_t>(a.act_dim);
  if (a.actions != nullptr && !a.finished) {
    msg.actions.assign(a.actions, a.actions + static_cast<std::size_t>(a.num_envs) *
                                                  static_cast<std::size_t>(a.act_dim));
  }
  msg.finished = a.finished;
  return msg;
}

training::ActionsOut to_actions(const EnvAction& msg) {
  training::ActionsOut a;
  a.session = msg.session;
  a.step = msg.step;
  a.num_envs = static_cast<int>(msg.num_envs);
  a.act_dim = static_cast<int>(msg.act_dim);
  a.finished = msg.finished;
  a.actions = msg.finished || msg.actions.empty() ? nullptr : msg.actions.data();
  return a;
}

EnvObservation recorded_observation(const training::RecordedStep& s, const std::string& task,
                                    const ros::Time& stamp) {
  EnvObservation o;
  o.header.stamp = stamp;
  o.header.frame_id = kEpisodeWorldFrame;
  o.step = static_cast<std::uint64_t>(s.t);
  o.is_reset = s.t == 0;
  o.task = task;
  o.num_envs = 1;
  o.obs_dim = static_cast<std::uint32_t>(s.observation.size());
  o.observations = s.observation;
  o.rewards = {s.reward};
  o.terminated = {static_cast<std::uint8_t>(s.terminated)};
  o.truncated = {static_cast<std::uint8_t>(s.truncated)};
  return o;
}

EnvAction recorded_action(const training::RecordedStep& s, const ros::Time& stamp) {
  EnvAction a;
  a.header.stamp = stamp;
  a.step = static_cast<std::uint64_t>(s.t - 1);
  a.num_envs = 1;
  a.act_dim = static_cast<std::uint32_t>(s.action.size());
  a.actions = s.action;
  return a;
}

EnvState recorded_state(const training::RecordedStep& s, const std::string& task,
                        const ros::Time& stamp) {
  EnvState state;
  state.header.stamp = stamp;
  state.step = static_cast<std::uint64_t>(s.t);
  state.task = task;
  state.qpos = s.qpos;
  state.qvel = s.qvel;
  return state;
}

}  // namespace ppos::nodes
