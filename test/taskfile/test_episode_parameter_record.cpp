// The sampled values of every training episode are recorded (issue 22 §2): a run of the
// randomised tasks/CartPoleSwingUp.yaml through ppos_train's path (EnvPoolStream ->
// StreamDriver -> TrainingRun -> OnlineTrainer) reports each finished episode with the values
// its environment drew, as Task::episode_parameters() gave them while the episode ran. ROS-free:
// the Episode message's fields are filled from these (test_message_conversion).

#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "ppos/envs/env_pool.hpp"
#include "ppos/training/env_pool_stream.hpp"
#include "ppos/training/stream_driver.hpp"
#include "ppos/training/training_run.hpp"
#include "task_file_support.hpp"

namespace ppos::taskfile {
namespace {

using testing_support::task_file;

std::vector<double> values_of(const envs::Task& task) {
  std::vector<double> values;
  for (const envs::EpisodeParameter& p : task.episode_parameters()) values.push_back(p.value);
  return values;
}

/// A small learner of `pool`'s task, `total_steps` environment steps.
core::PpoAgent small_agent(const envs::EnvPool& pool, long total_steps) {
  core::PpoConfig c;
  c.num_envs = pool.num_envs();
  c.rollout_steps = 50;
  c.repeat = 1;
  c.minibatch_size = 50;
  c.actor_hidden = {8};
  c.critic_hidden = {8};
  c.total_steps = total_steps;
  c.seed = 3;
  const envs::Task& t = pool.task(0);
  return core::PpoAgent(c, t.obs_dim(), t.act_dim(),
                        Eigen::Map<const core::Vector>(t.action_low().data(), t.act_dim()),
                        Eigen::Map<const core::Vector>(t.action_high().data(), t.act_dim()));
}

TEST(EpisodeParameterRecord, FinishedEpisodesCarryTheValuesTheirEnvironmentDrew) {
  envs::EnvPool pool(task_file("CartPoleSwingUp.yaml"), 2, 1, 11);
  const std::vector<std::string> names = pool.episode_parameter_names();
  ASSERT_FALSE(names.empty());  // the shipped file randomises
  EXPECT_EQ(names.front(), "body_mass/pole");

  training::RunSettings s;
  s.task = pool.task_reference();
  s.reward_term_names = pool.task(0).reward_term_names();
  s.schedule = core::EpochSchedule{0, 0};  // no evaluations: only the training episodes matter
  s.log_name = "test";
  // 600 steps of each environment: its 250-step episodes end at steps 250 and 500.
  auto run = std::make_unique<training::TrainingRun>(s, small_agent(pool, 1200),
                                                     [](training::LogLevel, const std::string&) {});
  training::StreamDriver driver(std::move(run), {"/ppos_sim"}, {}, {});
  training::SimulatorInfo info;
  info.task = pool.task_reference();
  info.obs_dim = pool.obs_dim();
  info.act_dim = pool.act_dim();
  info.num_envs = pool.num_envs();
  info.action_low = pool.task(0).action_low();
  info.action_high = pool.task(0).action_high();
  info.reward_term_names = pool.task(0).reward_term_names();
  info.parameter_names = names;
  driver.join(0, info);
  ASSERT_FALSE(driver.start().run_over);

  training::EnvPoolStream stream(pool);
  const training::ObservationView* view = &stream.reset();
  // Per environment, the values of the episode that the last step ran, read from the task
  // itself before the step (a finished environment is reset within the step).
  std::vector<std::vector<double>> drawn(2);
  std::vector<std::vector<double>> recorded;
  std::set<int> envs_ended;
  for (;;) {
    const training::StepReport& r = driver.step(0, *view);
    ASSERT_EQ(r.verdict, r.run_over ? training::Verdict::kEnded : training::Verdict::kAnswered);
    for (const core::EpisodeSummary& e : r) {
      ASSERT_EQ(e.parameter_values.size(), names.size());
      EXPECT_EQ(e.parameter_values, drawn[static_cast<std::size_t>(e.env)]) << "env " << e.env;
      recorded.push_back(e.parameter_values);
      envs_ended.insert(e.env);
    }
    if (r.run_over) break;
    ASSERT_TRUE(r.send);
    for (int i = 0; i < pool.num_envs(); ++i)
      drawn[static_cast<std::size_t>(i)] = values_of(pool.task(i));
    view = &stream.step(r.actions.actions);
  }
  EXPECT_EQ(recorded.size(), 4u);
  EXPECT_EQ(envs_ended, (std::set<int>{0, 1}));
  // Drawn anew every episode: no two episodes ran with the same pole mass.
  std::set<double> pole_masses;
  for (const std::vector<double>& v : recorded) pole_masses.insert(v.front());
  EXPECT_EQ(pole_masses.size(), recorded.size());
}

TEST(EpisodeParameterRecord, AnEpisodeOfATaskThatRandomisesNothingCarriesNoValues) {
  envs::EnvPool plain(task_file("InvertedPendulum.yaml"), 1, 1, 2);
  EXPECT_TRUE(plain.episode_parameter_names().empty());
  EXPECT_EQ(plain.num_episode_parameters(), 0);

  training::EnvPoolStream stream(plain);
  const core::EnvStepView reset = training::to_step_view(stream.reset());
  EXPECT_EQ(reset.episode_parameters, nullptr);
  std::vector<double> zero(static_cast<std::size_t>(plain.act_dim()), 0.0);
  const core::EnvStepView step = training::to_step_view(stream.step(zero.data()));
  EXPECT_EQ(step.episode_parameters, nullptr);
  EXPECT_EQ(step.num_episode_parameters, 0);
}

}  // namespace
}  // namespace ppos::taskfile
