// The conversions of core structs to ppos/* messages, field by field, without a roscore.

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

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
