// Seeds pair across methods: for one seed, PPO, PPORB and PPOS start from the same network
// parameters and see the same environment streams, so the paired tests of ppos_analyze compare
// the methods on common ground. Why it holds: PpoAgent draws the actor's and then the critic's
// initial weights from Rng(config.seed) before anything depends on the method (the clip settings
// only enter the loss); EnvPool seeds environment i with env_seed(seed, i); the test pool of
// TrainingRun takes seed + 1000003. Until the first update nothing the method changes has been
// used, so the whole first rollout (observations, sampled actions, rewards) is the same bits.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ppos/core/ppo_agent.hpp"
#include "ppos/envs/env_pool.hpp"

using namespace ppos;
using namespace ppos::core;

namespace {

constexpr int kEnvs = 2;
constexpr int kRolloutSteps = 64;

/// The configuration of a run of `method` with `seed`; every method gets its own alpha, as the
/// grids give it (PPORB 0.3, PPOS the task's).
PpoConfig config_of(ClipMethod method, std::uint64_t seed) {
  PpoConfig c;
  c.method = method;
  c.alpha = method == ClipMethod::kPporb ? "0.3" : "auto";
  c.num_envs = kEnvs;
  c.rollout_steps = kRolloutSteps;
  c.minibatch_size = 32;
  c.repeat = 8;
  c.learning_rate = 3e-3;  // large enough that the first update leaves the clip range
  c.actor_hidden = {16};
  c.critic_hidden = {16};
  c.total_steps = 100000;
  c.seed = seed;
  return c;
}

/// What one run does until and including its first update.
struct FirstRollout {
  Vector initial_actor, initial_log_std, initial_critic;
  std::vector<double> first_obs;
  std::vector<Matrix> actions;
  std::vector<std::vector<double>> observations, rewards;
  UpdateStats update;
  Vector updated_actor;
};

FirstRollout first_rollout(ClipMethod method, std::uint64_t seed) {
  envs::EnvPool pool("HalfCheetah", kEnvs, 1, seed);
  const envs::Task& task = pool.task(0);
  const int obs_dim = pool.obs_dim(), act_dim = pool.act_dim();
  PpoAgent agent(config_of(method, seed), obs_dim, act_dim,
                 Eigen::Map<const Vector>(task.action_low().data(), act_dim),
                 Eigen::Map<const Vector>(task.action_high().data(), act_dim));
  FirstRollout run;
  run.initial_actor = agent.policy().mean_net().params();
  run.initial_log_std = agent.policy().log_std();
  run.initial_critic = agent.critic().params();

  run.first_obs.resize(static_cast<std::size_t>(kEnvs * obs_dim));
  pool.reset(run.first_obs.data());
  agent.reset(0, Eigen::Map<const Matrix>(run.first_obs.data(), obs_dim, kEnvs));
  envs::StepBatch batch;
  while (!agent.ready_to_update()) {
    const Matrix& actions = agent.act(0);
    run.actions.push_back(actions);
    pool.step(actions.data(), batch);
    run.observations.push_back(batch.obs);
    run.rewards.push_back(batch.reward);
    Vector terminated(kEnvs), truncated(kEnvs);
    for (int i = 0; i < kEnvs; ++i) {
      terminated(i) = batch.terminated[static_cast<std::size_t>(i)];
      truncated(i) = batch.truncated[static_cast<std::size_t>(i)];
    }
    agent.observe(0, Eigen::Map<const Vector>(batch.reward.data(), kEnvs), terminated, truncated,
                  Eigen::Map<const Matrix>(batch.obs.data(), obs_dim, kEnvs),
                  Eigen::Map<const Matrix>(batch.final_obs.data(), obs_dim, kEnvs));
  }
  run.update = agent.update();
  run.updated_actor = agent.policy().mean_net().params();
  return run;
}

void expect_same_start(const FirstRollout& a, const FirstRollout& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.initial_actor, b.initial_actor);
  EXPECT_EQ(a.initial_log_std, b.initial_log_std);
  EXPECT_EQ(a.initial_critic, b.initial_critic);
  EXPECT_EQ(a.first_obs, b.first_obs);
  ASSERT_EQ(a.actions.size(), static_cast<std::size_t>(kRolloutSteps));
  ASSERT_EQ(a.actions.size(), b.actions.size());
  for (std::size_t t = 0; t < a.actions.size(); ++t) {
    EXPECT_EQ(a.actions[t], b.actions[t]) << "step " << t;
    EXPECT_EQ(a.observations[t], b.observations[t]) << "step " << t;
    EXPECT_EQ(a.rewards[t], b.rewards[t]) << "step " << t;
  }
}

}  // namespace

TEST(SeedPairing, OneSeedGivesEveryMethodTheSameStartAndTheSameFirstRollout) {
  const FirstRollout ppo = first_rollout(ClipMethod::kPpo, 5);
  const FirstRollout pporb = first_rollout(ClipMethod::kPporb, 5);
  const FirstRollout ppos = first_rollout(ClipMethod::kPpos, 5);
  expect_same_start(ppo, pporb, "ppo vs pporb");
  expect_same_start(ppo, ppos, "ppo vs ppos");

  // The comparison sees the methods: the first update left the clip range, and there the three
  // clipping functions differ, so the updated actors do.
  EXPECT_GT(ppo.update.clip_fraction, 0.0);
  EXPECT_NE(ppo.updated_actor, ppos.updated_actor);
  EXPECT_NE(pporb.updated_actor, ppos.updated_actor);
  EXPECT_NE(ppo.updated_actor, pporb.updated_actor);
}

TEST(SeedPairing, AnotherSeedGivesAnotherStart) {
  const FirstRollout a = first_rollout(ClipMethod::kPpos, 5);
  const FirstRollout b = first_rollout(ClipMethod::kPpos, 6);
  EXPECT_NE(a.initial_actor, b.initial_actor);
  EXPECT_NE(a.initial_critic, b.initial_critic);
  EXPECT_NE(a.first_obs, b.first_obs);
  EXPECT_NE(a.actions.front(), b.actions.front());
}
