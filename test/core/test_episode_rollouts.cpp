// Rollouts of whole episodes (rollout_episodes > 0): per-environment caches, carried-over steps,
// GAE per episode, updates at the episode count, checkpoints in this mode.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "ppos/core/checkpoint.hpp"
#include "ppos/core/episode_rollout_buffer.hpp"
#include "ppos/core/gae.hpp"
#include "ppos/core/online_trainer.hpp"

using namespace ppos::core;

namespace {

constexpr int kObs = 2, kAct = 1;

/// One step of N environments whose observation 0 is 100 * env + t (step t of the stream) and
/// whose log-probability is -(1000 * env + t): every stored sample says where it came from.
struct ScriptedStep {
  Matrix obs, next_obs, actions;
  Vector log_prob, rewards, terminated, truncated;

  ScriptedStep(int n, int t, const std::vector<int>& done_terminated,
               const std::vector<int>& done_truncated)
      : obs(Matrix::Zero(kObs, n)),
        next_obs(Matrix::Zero(kObs, n)),
        actions(Matrix::Zero(kAct, n)),
        log_prob(n),
        rewards(n),
        terminated(Vector::Zero(n)),
        truncated(Vector::Zero(n)) {
    for (int i = 0; i < n; ++i) {
      obs(0, i) = 100.0 * i + t;
      next_obs(0, i) = 100.0 * i + t + 0.5;
      log_prob(i) = -(1000.0 * i + t);
      rewards(i) = 1.0;
    }
    for (int i : done_terminated) terminated(i) = 1.0;
    for (int i : done_truncated) truncated(i) = 1.0;
  }
};

/// The steps t of env `env` that `batch` holds, in its order (from observation 0).
std::vector<int> steps_of(const RolloutBuffer& batch, int env) {
  std::vector<int> out;
  for (int k = 0; k < batch.num_samples(); ++k) {
    const double o = batch.obs()(0, k);
    if (static_cast<int>(o) / 100 == env) out.push_back(static_cast<int>(o) % 100);
  }
  return out;
}

std::vector<int> range(int first, int last) {
  std::vector<int> out;
  for (int t = first; t <= last; ++t) out.push_back(t);
  return out;
}

}  // namespace

// Env 0 ends an episode every 3 steps (terminated), env 1 every 5 (truncated).
TEST(EpisodeRolloutBuffer, TakesTheFinishedEpisodesWholeAndCarriesTheRunningOnesOver) {
  EpisodeRolloutBuffer buffer(2, kObs, kAct, /*initial_steps=*/2);  // grows on the way
  RolloutBuffer batch(4, 1, kObs, kAct);
  const auto step = [&](int t) {
    std::vector<int> term, trunc;
    if (t % 3 == 0) term.push_back(0);
    if (t % 5 == 0) trunc.push_back(1);
    const ScriptedStep s(2, t, term, trunc);
    buffer.add(s.obs, s.actions, s.log_prob, s.rewards, s.terminated, s.truncated, s.next_obs);
  };
  for (int t = 1; t <= 6; ++t) step(t);  // ends: env 0 at 3 and 6, env 1 at 5
  EXPECT_EQ(buffer.finished_episodes(), 3);
  EXPECT_EQ(buffer.finished_steps(), 11);
  EXPECT_EQ(buffer.running_steps(), 1);  // env 1's step 6
  buffer.take_finished(batch);
  ASSERT_EQ(batch.num_samples(), 11);
  EXPECT_EQ(steps_of(batch, 0), range(1, 6));
  EXPECT_EQ(steps_of(batch, 1), range(1, 5));
  EXPECT_EQ(buffer.finished_episodes(), 0);
  EXPECT_EQ(buffer.finished_steps(), 0);
  ASSERT_EQ(buffer.cache(1).size(), 1);
  EXPECT_EQ(buffer.cache(1).obs()(0, 0), 106.0);

  for (int t = 7; t <= 12; ++t) step(t);  // ends: env 0 at 9 and 12, env 1 at 10
  buffer.take_finished(batch);
  // Env 1's carried-over step 6 is learned from here, once, with the log-probability it was
  // stored with (that of the policy that acted); its steps 11 and 12 stay.
  EXPECT_EQ(steps_of(batch, 0), range(7, 12));
  EXPECT_EQ(steps_of(batch, 1), range(6, 10));
  for (int k = 0; k < batch.num_samples(); ++k) {
    const int env = static_cast<int>(batch.obs()(0, k)) / 100;
    const int t = static_cast<int>(batch.obs()(0, k)) % 100;
    EXPECT_EQ(batch.log_prob()(k), -(1000.0 * env + t));
    EXPECT_EQ(batch.next_obs()(0, k), batch.obs()(0, k) + 0.5);
    // Each episode's last step, and only it, ends it.
    EXPECT_EQ(batch.terminated()(k), env == 0 && t % 3 == 0 ? 1.0 : 0.0) << k;
    EXPECT_EQ(batch.truncated()(k), env == 1 && t % 5 == 0 ? 1.0 : 0.0) << k;
  }
  EXPECT_EQ(buffer.running_steps(), 2);
}

TEST(EpisodeRolloutBuffer, AResetCutsTheRunningEpisodesWithoutCountingThem) {
  EpisodeRolloutBuffer buffer(2, kObs, kAct, 4);
  for (int t = 1; t <= 4; ++t) {
    const ScriptedStep s(2, t, t == 2 ? std::vector<int>{0} : std::vector<int>{}, {});
    buffer.add(s.obs, s.actions, s.log_prob, s.rewards, s.terminated, s.truncated, s.next_obs);
  }
  buffer.truncate_last();
  EXPECT_EQ(buffer.finished_episodes(), 1);  // only env 0's episode ended
  EXPECT_EQ(buffer.finished_steps(), 8);     // the cut ones are learned from
  RolloutBuffer batch(1, 1, kObs, kAct);
  buffer.take_finished(batch);
  ASSERT_EQ(batch.num_samples(), 8);
  // Env 0: ended at 2, cut at 4; env 1: cut at 4.
  const std::vector<double> truncated = {0, 0, 0, 1, 0, 0, 0, 1};
  const std::vector<double> terminated = {0, 1, 0, 0, 0, 0, 0, 0};
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(batch.truncated()(k), truncated[k]) << k;
    EXPECT_EQ(batch.terminated()(k), terminated[k]) << k;
  }
  EXPECT_EQ(buffer.running_steps(), 0);
}

// The batch is one environment's stream of whole episodes: GAE over it is GAE per episode.
// Numbers by hand, gamma = lambda = 0.5:
//   episode A (terminated after 2 steps): r = 1, 2; V = 0.5, 0.25; no bootstrap
//     A_2 = 2 - 0.25 = 1.75; delta_1 = 1 + 0.5 * 0.25 - 0.5 = 0.625; A_1 = 0.625 + 0.25 * 1.75
//     = 1.0625
//   episode B (truncated after 1 step): r = 1, V = 0.5, V(final observation) = 2
//     A = 1 + 0.5 * 2 - 0.5 = 1.5
//   episode C (terminated after 1 step, its next value 8 must not count): r = 3, V = 1: A = 2
TEST(EpisodeRolloutBuffer, GaeOverTheBatchIsGaePerEpisode) {
  const Vector rewards = (Vector(4) << 1, 2, 1, 3).finished();
  const Vector values = (Vector(4) << 0.5, 0.25, 0.5, 1).finished();
  // next values: V(s_2) = 0.25 inside episode A, then the final observations' values
  const Vector next_values = (Vector(4) << 0.25, 4, 2, 8).finished();
  const Vector terminated = (Vector(4) << 0, 1, 0, 1).finished();
  const Vector truncated = (Vector(4) << 0, 0, 1, 0).finished();
  Vector advantages, returns;
  compute_gae(rewards, values, next_values, terminated, truncated, 1, 0.5, 0.5, advantages,
              returns);
  EXPECT_DOUBLE_EQ(advantages(0), 1.0625);
  EXPECT_DOUBLE_EQ(advantages(1), 1.75);
  EXPECT_DOUBLE_EQ(advantages(2), 1.5);
  EXPECT_DOUBLE_EQ(advantages(3), 2.0);
  EXPECT_DOUBLE_EQ(returns(2), 2.0);
}

namespace {

PpoConfig episode_config() {
  PpoConfig c;
  c.num_envs = 2;
  c.rollout_episodes = 3;
  c.rollout_steps = 2;  // initial capacity only
  c.repeat = 1;
  c.minibatch_size = 4;
  c.actor_hidden = {8};
  c.critic_hidden = {8};
  c.total_steps = 1000;
  c.seed = 5;
  return c;
}

PpoAgent make_agent(const PpoConfig& c) {
  return PpoAgent(c, kObs, kAct, Vector::Constant(1, -1.0), Vector::Constant(1, 1.0));
}

/// Drives an agent with env 0 ending every 3 steps (terminated) and env 1 every 5 (truncated);
/// returns the stats of the updates and the stream steps after which they ran.
struct Driver {
  explicit Driver(PpoAgent& a, int start = 0) : agent(a), t(start) {}
  PpoAgent& agent;
  int t;
  std::vector<UpdateStats> updates;
  std::vector<int> update_steps;

  void reset() {
    ScriptedStep s(agent.num_envs(), t, {}, {});
    agent.reset(0, s.obs);
  }
  void run(int steps) {
    for (int k = 0; k < steps; ++k) {
      ++t;
      std::vector<int> term, trunc;
      if (t % 3 == 0) term.push_back(0);
      if (t % 5 == 0) trunc.push_back(1);
      ScriptedStep s(agent.num_envs(), t, term, trunc);
      agent.act(0);
      agent.observe(0, s.rewards, s.terminated, s.truncated, s.obs, s.next_obs);
      if (agent.ready_to_update()) {
        updates.push_back(agent.update());
        update_steps.push_back(t);
      }
    }
  }
};

}  // namespace

TEST(EpisodeRollouts, AnUpdateRunsWhenTheEpisodeCountIsReachedOnTheWholeEpisodes) {
  PpoAgent agent = make_agent(episode_config());
  Driver d(agent);
  d.reset();
  d.run(12);
  // Episodes end at 3, 5, 6 (3rd: update over env 0's 1..6 and env 1's 1..5 = 11 samples),
  // then 9, 10, 12 (update over env 0's 7..12 and env 1's 6..10, step 6 carried over = 11).
  ASSERT_EQ(d.update_steps, (std::vector<int>{6, 12}));
  EXPECT_EQ(d.updates[0].samples, 11);
  EXPECT_EQ(d.updates[1].samples, 11);
  EXPECT_EQ(d.updates[0].minibatches, 3);  // 4 + 4 + 3
  EXPECT_EQ(agent.gradient_steps(), 6);
  EXPECT_EQ(agent.env_steps(), 24);
  EXPECT_EQ(agent.rollout_episodes_ended(), 0);
  EXPECT_EQ(agent.learnable_samples(), 0);
  EXPECT_EQ(agent.episode_caches().running_steps(), 2);  // env 1's 11 and 12
  // The schedule follows the budget: 1 - 24 / 1000 after the second update.
  EXPECT_DOUBLE_EQ(agent.learning_rate(), agent.config().learning_rate * (1.0 - 24.0 / 1000.0));
  EXPECT_EQ(agent.config().total_updates(), 0);  // not known in advance
}

TEST(EpisodeRollouts, TheSameSeedGivesTheSameRun) {
  PpoAgent a = make_agent(episode_config()), b = make_agent(episode_config());
  Driver da(a), db(b);
  da.reset();
  db.reset();
  da.run(40);
  db.run(40);
  ASSERT_EQ(da.updates.size(), db.updates.size());
  EXPECT_EQ(a.policy().mean_net().params(), b.policy().mean_net().params());
  EXPECT_EQ(a.critic().params(), b.critic().params());
}

// OnlineTrainer: the conservative prediction covers every update; the run ends at the update
// that spends a gradient-step budget.
TEST(EpisodeRollouts, OnlineTrainerPredictsEveryUpdateAndEndsAtAGradientBudget) {
  PpoConfig c = episode_config();
  c.budget_unit = BudgetUnit::kGradientSteps;
  c.total_steps = 10;  // 3 gradient steps per update (11 samples): the 4th update reaches it
  OnlineTrainer trainer(make_agent(c), 0);
  std::vector<UpdateStats> updates;
  std::vector<double> obs(2 * kObs, 0.0), final_obs(2 * kObs, 0.0), rewards(2, 1.0);
  std::vector<std::uint8_t> terminated(2, 0), truncated(2, 0);
  EnvStepView view;
  view.is_reset = true;
  view.observations = obs.data();
  ASSERT_NE(trainer.step(0, view).actions, nullptr);
  view.is_reset = false;
  view.rewards = rewards.data();
  view.terminated = terminated.data();
  view.truncated = truncated.data();
  view.final_observations = final_obs.data();
  int t = 0;
  while (!trainer.finished() && t < 1000) {
    ++t;
    terminated[0] = t % 3 == 0;
    truncated[1] = t % 5 == 0;
    obs[0] = t;
    const bool predicted = trainer.next_step_updates(0);
    const std::size_t before = updates.size();
    const StepOutcome& out = trainer.step(0, view);
    if (out.update) updates.push_back(*out.update);
    const Matrix* actions = out.actions;
    if (updates.size() != before || actions == nullptr) {
      EXPECT_TRUE(predicted) << "step " << t;
    }
  }
  ASSERT_TRUE(trainer.finished());
  ASSERT_EQ(updates.size(), 4u);
  EXPECT_EQ(t, 24);
  EXPECT_EQ(updates.back().gradient_steps, 12);
  EXPECT_EQ(trainer.agent().budget_used(), 12);
  EXPECT_DOUBLE_EQ(trainer.agent().learning_rate(), 0.0);
}

// What a checkpoint does with the caches: it does not store them (like the partly collected
// fixed-length rollout), so a resumed learner starts with empty caches: the episodes in progress
// at the save, and the finished ones not yet learned from, are not learned from. The resumed run
// starts a new stream (a reset) and counts its episodes from 0.
TEST(EpisodeRollouts, AResumedLearnerStartsWithEmptyCachesAndCountsItsEpisodesAfresh) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("ppos_episode_resume_test_" + std::to_string(::getpid()) + ".ckpt"))
                               .string();
  PpoAgent agent = make_agent(episode_config());
  Driver d(agent);
  d.reset();
  d.run(10);  // one update at 6; then env 0 ended at 9, env 1 at 10; env 0's step 10 runs
  ASSERT_EQ(d.updates.size(), 1u);
  ASSERT_EQ(agent.rollout_episodes_ended(), 2);
  ASSERT_EQ(agent.learnable_samples(), 3 + 5);
  save_checkpoint(path, agent);
  PpoAgent resumed = load_checkpoint(path).agent;
  std::filesystem::remove(path);
  EXPECT_EQ(resumed.config().rollout_episodes, 3);
  EXPECT_EQ(resumed.rollout_episodes_ended(), 0);
  EXPECT_EQ(resumed.learnable_samples(), 0);
  EXPECT_EQ(resumed.episode_caches().running_steps(), 0);
  EXPECT_EQ(resumed.env_steps(), 20);
  EXPECT_EQ(resumed.gradient_steps(), 3);
  // The resumed stream: the third episode to end after the resume (env 0 at 12, 15; env 1 at
  // 15) triggers the update, over the steps since the resume only: env 0's 11..15, env 1's 11..15.
  Driver r(resumed, 10);
  r.reset();
  r.run(5);
  ASSERT_EQ(r.update_steps, (std::vector<int>{15}));
  EXPECT_EQ(r.updates[0].samples, 10);
}
