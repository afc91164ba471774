// The conversions between the package's structs and ppos/* messages, field by field, without a
// roscore: the run's messages, a simulator's observations and actions both ways, what its
// env_info says, and the steps of a recorded test episode.

#include <gtest/gtest.h>

#include "ppos/ros/message_conversion.hpp"

using namespace ppos;

TEST(MessageConversion, EpisodeCarriesBothCountersAndTheRewardTerms) {
  core::EpisodeSummary e;
  e.env = 3;
  e.episode_return = 12.5;
  e.length = 40;
  e.reward_terms = {10.0, 2.5};
  e.mean_entropy = 0.7;
  e.terminated = true;
  e.env_steps = 1234;
  e.gradient_steps = 567;
  const Episode m = nodes::to_message(e, {"forward", "alive"}, ros::Time(5, 6));
  EXPECT_EQ(m.header.stamp, ros::Time(5, 6));
  EXPECT_EQ(m.env, 3u);
  EXPECT_EQ(m.episode_return, 12.5);
  EXPECT_EQ(m.length, 40u);
  EXPECT_TRUE(m.terminated);
  EXPECT_EQ(m.env_steps, 1234u);
  EXPECT_EQ(m.gradient_steps, 567u);
  EXPECT_EQ(m.reward_term_names, (std::vector<std::string>{"forward", "alive"}));
  EXPECT_EQ(m.reward_terms, (std::vector<double>{10.0, 2.5}));
  EXPECT_EQ(m.mean_entropy, 0.7);
  EXPECT_EQ(m.sim, "");  // in-process (ppos_train): no simulator node
  EXPECT_EQ(nodes::to_message(e, {"forward", "alive"}, ros::Time(5, 6), "/ppos_sim_1").sim,
            "/ppos_sim_1");
  // A task that randomises nothing: no parameters, whatever names are given.
  EXPECT_TRUE(m.parameter_names.empty());
  EXPECT_TRUE(m.parameter_values.empty());
  EXPECT_TRUE(nodes::to_message(e, {"forward", "alive"}, ros::Time(5, 6), "", {"gravity/z"})
                  .parameter_names.empty());
}

TEST(MessageConversion, EpisodeCarriesTheParametersItsEnvironmentDrew) {
  core::EpisodeSummary e;
  e.length = 10;
  e.parameter_values = {1.25, -0.5};
  const std::vector<std::string> names = {"body_mass/pole", "gravity/z"};
  const Episode m = nodes::to_message(e, {}, ros::Time(1, 0), "/ppos_sim", names);
  EXPECT_EQ(m.parameter_names, names);
  EXPECT_EQ(m.parameter_values, (std::vector<double>{1.25, -0.5}));
  EXPECT_EQ(m.sim, "/ppos_sim");
}

TEST(MessageConversion, UpdateStatsCarriesEveryStatisticAndTheTimeBreakdown) {
  core::UpdateStats s;
  s.update_index = 4;
  s.env_steps = 8192;
  s.gradient_steps = 1280;
  s.samples = 2048;
  s.minibatches = 320;
  s.policy_loss = -0.1;
  s.value_loss = 0.2;
  s.entropy = 0.3;
  s.approx_kl = 0.04;
  s.clip_fraction = 0.05;
  s.max_ratio_deviation = 0.6;
  s.learning_rate = 7e-4;
  s.grad_norm = 0.8;
  s.explained_variance = 0.9;
  training::RunTimes t;
  t.simulator = 1.0;
  t.acting = 2.0;
  t.updating = 3.0;
  t.evaluating = 4.0;
  const UpdateStats m = nodes::to_message(s, 1500.0, 0.25, t, ros::Time(7, 0));
  EXPECT_EQ(m.header.stamp, ros::Time(7, 0));
  EXPECT_EQ(m.update, 4u);
  EXPECT_EQ(m.env_steps, 8192u);
  EXPECT_EQ(m.gradient_steps, 1280u);
  EXPECT_EQ(m.samples, 2048u);
  EXPECT_EQ(m.minibatches, 320u);
  EXPECT_EQ(m.policy_loss, -0.1);
  EXPECT_EQ(m.value_loss, 0.2);
  EXPECT_EQ(m.entropy, 0.3);
  EXPECT_EQ(m.approx_kl, 0.04);
  EXPECT_EQ(m.clip_fraction, 0.05);
  EXPECT_EQ(m.max_ratio_deviation, 0.6);
  EXPECT_EQ(m.learning_rate, 7e-4);
  EXPECT_EQ(m.grad_norm, 0.8);
  EXPECT_EQ(m.explained_variance, 0.9);
  EXPECT_EQ(m.steps_per_second, 1500.0);
  EXPECT_EQ(m.update_seconds, 0.25);
  EXPECT_EQ(m.simulator_seconds, 1.0);
  EXPECT_EQ(m.acting_seconds, 2.0);
  EXPECT_EQ(m.updating_seconds, 3.0);
  EXPECT_EQ(m.evaluating_seconds, 4.0);
  EXPECT_NE(t.breakdown().find("updates 3.0 s (30.0%)"), std::string::npos) << t.breakdown();
}

TEST(MessageConversion, EvaluationCarriesItsEpochCountersAndReturns) {
  const evaluation::EvaluationResult r = evaluation::summarize_episodes({1.0, 3.0}, {10, 20});
  const Evaluation m = nodes::to_message(r, 2, 4096, 640, ros::Time(9, 0));
  EXPECT_EQ(m.epoch, 2u);
  EXPECT_EQ(m.env_steps, 4096u);
  EXPECT_EQ(m.gradient_steps, 640u);
  EXPECT_EQ(m.episodes, 2u);
  EXPECT_EQ(m.mean_return, 2.0);
  EXPECT_EQ(m.std_return, 1.0);
  EXPECT_EQ(m.mean_length, 15.0);
  EXPECT_EQ(m.returns, (std::vector<double>{1.0, 3.0}));
}

TEST(MessageConversion, RunInfoSaysWhatTheRunIs) {
  core::PpoConfig c;
  c.num_envs = 2;
  c.actor_hidden = {8};
  c.critic_hidden = {8};
  c.total_steps = 4000;
  c.seed = 11;
  c.set("budget_unit", "gradient_steps");
  c.set("alpha", "0.25");
  training::RunSettings s;
  s.task = "InvertedPendulum";
  s.alpha_setting = "0.25";
  s.schedule = core::EpochSchedule{};  // no evaluator: no test environments needed
  const training::TrainingRun run(
      s, core::PpoAgent(c, 4, 1, core::Vector::Constant(1, -3.0), core::Vector::Constant(1, 3.0)),
      {});
  const RunInfo m = nodes::run_info_message(run, ros::Time(1, 0));
  EXPECT_EQ(m.task, "InvertedPendulum");
  EXPECT_EQ(m.method, "ppos");
  EXPECT_EQ(m.alpha, 0.25);
  EXPECT_EQ(m.alpha_setting, "0.25");
  EXPECT_EQ(m.seed, 11u);
  EXPECT_EQ(m.total_steps, 4000u);
  EXPECT_EQ(m.budget_unit, "gradient_steps");
  EXPECT_EQ(m.env_steps, 0u);
  EXPECT_EQ(m.gradient_steps, 0u);
  EXPECT_EQ(m.obs_dim, 4u);
  EXPECT_EQ(m.act_dim, 1u);
  EXPECT_EQ(m.num_envs, 2u);
  EXPECT_EQ(m.config, run.agent().config().to_text());
  EXPECT_FALSE(m.ppos_version.empty());
}

TEST(MessageConversion, AnObservationSaysWhoseActionsProducedItAndReadsBackAsAView) {
  envs::StepBatch batch;
  batch.obs = {1, 2, 3, 4};
  batch.final_obs = {1, 2, 9, 9};
  batch.reward = {0.5, -0.5};
  batch.terminated = {0, 1};
  batch.truncated = {0, 0};
  batch.reward_terms = {0.25, 0.25, -0.5, 0.0};
  batch.episode_parameters = {1.1, 0.0, 1.3, -2.0};  // env 1's episode ended: its values
  nodes::ObservationFields f;
  f.session = 7;
  f.step = 3;
  f.task = "InvertedPendulum";
  f.num_envs = 2;
  f.obs_dim = 2;
  f.actions_from = "/ppos_trainer";
  f.frame_id = "world";
  const std::vector<std::string> parameters = {"body_mass/pole", "gravity/z"};
  const EnvObservation m =
      nodes::to_message(f, batch, {"alive", "cost"}, ros::Time(2, 0), parameters);
  EXPECT_EQ(m.header.stamp, ros::Time(2, 0));
  EXPECT_EQ(m.header.frame_id, "world");
  EXPECT_EQ(m.session, 7u);
  EXPECT_EQ(m.step, 3u);
  EXPECT_FALSE(m.is_reset);
  EXPECT_EQ(m.observations, batch.obs);
  EXPECT_EQ(m.final_observations, batch.final_obs);
  EXPECT_EQ(m.reward_terms, batch.reward_terms);
  EXPECT_EQ(m.reward_term_names, (std::vector<std::string>{"alive", "cost"}));
  EXPECT_EQ(m.actions_from, "/ppos_trainer");
  EXPECT_EQ(m.parameter_names, parameters);
  EXPECT_EQ(m.episode_parameters, batch.episode_parameters);

  const training::ObservationView v = nodes::to_view(m, "/ppos_sim", 42);
  EXPECT_EQ(v.publisher, "/ppos_sim");
  EXPECT_EQ(v.actions_from, "/ppos_trainer");
  EXPECT_EQ(v.received_ns, 42);
  EXPECT_EQ(v.session, 7u);
  EXPECT_EQ(v.step, 3u);
  EXPECT_EQ(v.task, "InvertedPendulum");
  EXPECT_EQ(v.num_envs, 2u);
  EXPECT_EQ(v.obs_dim, 2u);
  EXPECT_EQ(v.observations.data, m.observations.data());  // a view, not a copy
  EXPECT_EQ(v.observations.size, 4u);
  EXPECT_EQ(v.rewards.size, 2u);
  EXPECT_EQ(v.terminated.data[1], 1);
  EXPECT_EQ(v.reward_terms.size, 4u);
  const core::EnvStepView step = training::to_step_view(v);
  EXPECT_EQ(step.rewards, m.rewards.data());
  EXPECT_EQ(step.final_observations, m.final_observations.data());
  EXPECT_EQ(v.episode_parameters.data, m.episode_parameters.data());
  EXPECT_EQ(v.episode_parameters.size, 4u);
  EXPECT_EQ(step.episode_parameters, m.episode_parameters.data());
  EXPECT_EQ(step.num_episode_parameters, 2);

  // A reset ends no episode: the names, no values.
  f.is_reset = true;
  const EnvObservation reset =
      nodes::to_message(f, batch, {"alive", "cost"}, ros::Time(2, 0), parameters);
  EXPECT_EQ(reset.parameter_names, parameters);
  EXPECT_TRUE(reset.episode_parameters.empty());
  EXPECT_EQ(training::to_step_view(nodes::to_view(reset, "/ppos_sim", 0)).episode_parameters,
            nullptr);
}

TEST(MessageConversion, AnActionMessageCarriesTheAnswerOrTheRunsEnd) {
  const std::vector<double> actions = {0.1, -0.2, 0.3};
  training::ActionsOut a;
  a.session = 9;
  a.step = 4;
  a.num_envs = 3;
  a.act_dim = 1;
  a.actions = actions.data();
  const EnvAction m = nodes::to_message(a, ros::Time(3, 0));
  EXPECT_EQ(m.header.stamp, ros::Time(3, 0));
  EXPECT_EQ(m.session, 9u);
  EXPECT_EQ(m.step, 4u);
  EXPECT_EQ(m.num_envs, 3u);
  EXPECT_EQ(m.act_dim, 1u);
  EXPECT_EQ(m.actions, actions);
  EXPECT_FALSE(m.finished);
  const training::ActionsOut back = nodes::to_actions(m);
  EXPECT_EQ(back.actions, m.actions.data());
  EXPECT_FALSE(back.finished);

  a.finished = true;  // the run is over: no actions
  const EnvAction end = nodes::to_message(a, ros::Time(3, 0));
  EXPECT_TRUE(end.finished);
  EXPECT_TRUE(end.actions.empty());
  EXPECT_EQ(end.step, 4u);
  EXPECT_TRUE(nodes::to_actions(end).finished);
  EXPECT_EQ(nodes::to_actions(end).actions, nullptr);
}

TEST(MessageConversion, WhatASimulatorRunsComesFromItsEnvInfo) {
  EnvInfo::Response e;
  e.node = "/ppos_sim";
  e.task = "Hopper";
  e.obs_dim = 11;
  e.act_dim = 3;
  e.num_envs = 8;
  e.action_low = {-1, -1, -1};
  e.action_high = {1, 1, 1};
  e.reward_term_names = {"forward"};
  e.task_options = "clamp_actions = false\n";
  e.parameter_names = {"body_mass/torso"};
  const training::SimulatorInfo i = nodes::to_info(e);
  EXPECT_EQ(i.node, "/ppos_sim");
  EXPECT_EQ(i.task, "Hopper");
  EXPECT_EQ(i.obs_dim, 11);
  EXPECT_EQ(i.act_dim, 3);
  EXPECT_EQ(i.num_envs, 8);
  EXPECT_EQ(i.action_low, e.action_low);
  EXPECT_EQ(i.action_high, e.action_high);
  EXPECT_EQ(i.reward_term_names, e.reward_term_names);
  EXPECT_EQ(i.task_options, e.task_options);
  EXPECT_EQ(i.parameter_names, e.parameter_names);
}

TEST(MessageConversion, ARecordedStepIsAnObservationTheActionThatLedToItAndItsState) {
  training::RecordedStep s;
  s.t = 5;
  s.observation = {1.0, 2.0};
  s.action = {0.5};
  s.reward = 1.5;
  s.truncated = true;
  s.qpos = {0.1, 0.2};
  s.qvel = {0.3};
  const ros::Time t(1, 500);
  const EnvObservation o = nodes::recorded_observation(s, "InvertedPendulum", t);
  EXPECT_EQ(o.header.stamp, t);
  EXPECT_EQ(o.header.frame_id, "world");
  EXPECT_EQ(o.step, 5u);
  EXPECT_FALSE(o.is_reset);
  EXPECT_EQ(o.task, "InvertedPendulum");
  EXPECT_EQ(o.num_envs, 1u);
  EXPECT_EQ(o.obs_dim, 2u);
  EXPECT_EQ(o.observations, s.observation);
  EXPECT_EQ(o.rewards, std::vector<double>{1.5});
  EXPECT_EQ(o.terminated, std::vector<std::uint8_t>{0});
  EXPECT_EQ(o.truncated, std::vector<std::uint8_t>{1});
  const EnvAction a = nodes::recorded_action(s, t);
  EXPECT_EQ(a.step, 4u);  // the step it answered
  EXPECT_EQ(a.num_envs, 1u);
  EXPECT_EQ(a.act_dim, 1u);
  EXPECT_EQ(a.actions, s.action);
  const EnvState state = nodes::recorded_state(s, "InvertedPendulum", t);
  EXPECT_EQ(state.step, 5u);
  EXPECT_EQ(state.task, "InvertedPendulum");
  EXPECT_EQ(state.qpos, s.qpos);
  EXPECT_EQ(state.qvel, s.qvel);
  s.t = 0;
  EXPECT_TRUE(nodes::recorded_observation(s, "InvertedPendulum", t).is_reset);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
