// Several blocks of environments (simulators) that step independently: the sample-count
// rollout, carried-over columns, drop and rejoin, determinism given the arrival order,
// checkpoints, and InvertedPendulum learnt from two interleaved pools.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "ppos/core/binary_io.hpp"
#include "ppos/core/checkpoint.hpp"
#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/gae.hpp"
#include "ppos/core/online_trainer.hpp"
#include "ppos/core/rng.hpp"
#include "ppos/envs/env_pool.hpp"
#include "ppos/envs/task.hpp"
#include "ppos/envs/task_registry.hpp"

using namespace ppos::core;

namespace {

constexpr int kObs = 2, kAct = 1;

/// One step of `n` slots starting at `first` at time t: observation 0 is 1000 * slot + t and the
/// log-probability -(1000 * slot + t), so every stored sample says where it came from.
struct ScriptedStep {
  Matrix obs, next_obs, actions;
  Vector log_prob, rewards, terminated, truncated;

  ScriptedStep(int first, int n, int t)
      : obs(Matrix::Zero(kObs, n)),
        next_obs(Matrix::Zero(kObs, n)),
        actions(Matrix::Zero(kAct, n)),
        log_prob(n),
        rewards(Vector::Ones(n)),
        terminated(Vector::Zero(n)),
        truncated(Vector::Zero(n)) {
    for (int i = 0; i < n; ++i) {
      obs(0, i) = 1000.0 * (first + i) + t;
      next_obs(0, i) = obs(0, i) + 0.5;
      log_prob(i) = -obs(0, i);
    }
  }
};

int slot_of(double o) {
  return static_cast<int>(o) / 1000;
}
int time_of(double o) {
  return static_cast<int>(o) % 1000;
}

PpoConfig block_config(long total_steps) {
  PpoConfig c;
  c.num_envs = 8;
  c.rollout_steps = 256;  // 2,048 samples per rollout, whatever the blocks
  c.repeat = 1;
  c.minibatch_size = 512;
  c.actor_hidden = {8};
  c.critic_hidden = {8};
  c.total_steps = total_steps;
  c.seed = 7;
  return c;
}

PpoAgent make_agent(const PpoConfig& c) {
  return PpoAgent(c, kObs, kAct, Vector::Constant(1, -1.0), Vector::Constant(1, 1.0));
}

/// A synthetic simulator of `n` environments: random observations, reward 1 + env, env i's
/// episodes end every 5 + i steps (env 0 terminates, the others are truncated).
struct ScriptedSim {
  int n;
  std::vector<double> obs, final_obs, rewards;
  std::vector<std::uint8_t> terminated, truncated;
  Rng rng;
  long t = 0;

  ScriptedSim(int num_envs, std::uint64_t seed)
      : n(num_envs),
        obs(static_cast<std::size_t>(n * kObs)),
        final_obs(obs.size()),
        rewards(static_cast<std::size_t>(n)),
        terminated(static_cast<std::size_t>(n)),
        truncated(static_cast<std::size_t>(n)),
        rng(seed) {}

  EnvStepView reset_view() {
    t = 0;
    for (double& x : obs) x = rng.normal();
    EnvStepView v;
    v.is_reset = true;
    v.observations = obs.data();
    return v;
  }

  EnvStepView next() {
    ++t;
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < kObs; ++k) {
        const std::size_t j = static_cast<std::size_t>(i * kObs + k);
        final_obs[j] = rng.normal();
        obs[j] = final_obs[j];
      }
      rewards[static_cast<std::size_t>(i)] = 1.0 + i;
      const bool done = t % (5 + i) == 0;
      terminated[static_cast<std::size_t>(i)] = done && i == 0;
      truncated[static_cast<std::size_t>(i)] = done && i != 0;
    }
    EnvStepView v;
    v.observations = obs.data();
    v.rewards = rewards.data();
    v.terminated = terminated.data();
    v.truncated = truncated.data();
    v.final_observations = final_obs.data();
    return v;
  }
};

std::string serialized(const PpoAgent& agent) {
  BinaryWriter out;
  agent.serialize(out);
  return out.bytes();
}

}  // namespace

// --- SampleRolloutBuffer --------------------------------------------------------------------

// Slots 0-1 are block A, slots 2-4 block B; A gives three steps per step of B. The rollout holds
// exactly 10 samples; the message that passes the count gives its first columns, the rest go
// into the next rollout with their log-probabilities; no stored step is learned twice or lost.
TEST(SampleRolloutBuffer, FillsToExactlyTheTargetAndCarriesTheRestOverOnce) {
  SampleRolloutBuffer buffer(10, kObs, kAct, /*initial_steps=*/1);  // grows on the way
  const int a = buffer.add_slots(2), b = buffer.add_slots(3);
  ASSERT_EQ(a, 0);
  ASSERT_EQ(b, 2);
  RolloutBuffer batch(1, 1, kObs, kAct);
  std::multiset<std::pair<int, int>> stored, learned;  // (slot, t)
  int ta = 0, tb = 0;
  const auto step = [&](int first, int n, int& t) {
    const ScriptedStep s(first, n, ++t);
    buffer.add(first, s.obs, s.actions, s.log_prob, s.rewards, s.terminated, s.truncated,
               s.next_obs);
    for (int i = 0; i < n; ++i) stored.insert({first + i, t});
  };
  const auto take = [&] {
    buffer.take(batch);
    for (int k = 0; k < batch.num_samples(); ++k) {
      const double o = batch.obs()(0, k);
      learned.insert({slot_of(o), time_of(o)});
      EXPECT_EQ(batch.log_prob()(k), -o);  // stored with the sample, not recomputed
      EXPECT_EQ(batch.next_obs()(0, k), o + 0.5);
    }
  };
  step(a, 2, ta);  // 2
  step(a, 2, ta);  // 4
  step(a, 2, ta);  // 6
  step(b, 3, tb);  // 9
  EXPECT_FALSE(buffer.full());
  step(a, 2, ta);  // 10 with column 0; slot 1's step 4 goes into the next rollout
  EXPECT_TRUE(buffer.full());
  EXPECT_EQ(buffer.next_samples(), 1);
  // B's pending actions were answered after the rollout filled: the next rollout's too.
  step(b, 3, tb);
  EXPECT_EQ(buffer.current_samples(), 10);
  EXPECT_EQ(buffer.next_samples(), 4);
  EXPECT_EQ(buffer.current_steps(0), 4);
  EXPECT_EQ(buffer.current_steps(1), 3);
  EXPECT_EQ(buffer.cache(1).size(), 4);
  EXPECT_EQ(buffer.current_steps(2), 1);
  EXPECT_EQ(buffer.cache(2).size(), 2);
  take();
  ASSERT_EQ(batch.num_samples(), 10);
  // Slot by slot, each segment in time order and cut as truncated at its end only.
  const std::vector<std::pair<int, int>> order{{0, 1}, {0, 2}, {0, 3}, {0, 4}, {1, 1},
                                               {1, 2}, {1, 3}, {2, 1}, {3, 1}, {4, 1}};
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(slot_of(batch.obs()(0, k)), order[k].first) << k;
    EXPECT_EQ(time_of(batch.obs()(0, k)), order[k].second) << k;
    const bool last = k == 3 || k >= 6;
    EXPECT_EQ(batch.truncated()(k), last ? 1.0 : 0.0) << k;
  }
  // The carried steps start the next rollout: slot 1's step 4, B's steps 2.
  EXPECT_EQ(buffer.current_samples(), 4);
  EXPECT_EQ(buffer.next_samples(), 0);
  EXPECT_EQ(buffer.cache(1).obs()(0, 0), 1004.0);
  EXPECT_EQ(buffer.cache(1).log_prob()(0), -1004.0);
  EXPECT_EQ(buffer.cache(2).truncated()(0), 0.0);  // the cut is the batch's, not the episode's

  step(a, 2, ta);  // 6
  step(a, 2, ta);  // 8
  step(b, 3, tb);  // 10 with columns 0 and 1; slot 4's step 3 goes on
  EXPECT_TRUE(buffer.full());
  EXPECT_EQ(buffer.next_samples(), 1);
  take();
  ASSERT_EQ(batch.num_samples(), 10);
  EXPECT_EQ(buffer.current_samples(), 1);
  EXPECT_EQ(buffer.current_steps(4), 1);
  // Slots 0 and 1 gave steps 5, 6 (and slot 1 its carried 4); slot 4 only its carried 2.
  std::vector<std::pair<int, int>> second;
  for (int k = 0; k < 10; ++k)
    second.push_back({slot_of(batch.obs()(0, k)), time_of(batch.obs()(0, k))});
  EXPECT_EQ(second,
            (std::vector<std::pair<int, int>>{
                {0, 5}, {0, 6}, {1, 4}, {1, 5}, {1, 6}, {2, 2}, {2, 3}, {3, 2}, {3, 3}, {4, 2}}));

  step(b, 3, tb);  // 4
  step(b, 3, tb);  // 7
  step(b, 3, tb);  // 10 exactly
  EXPECT_TRUE(buffer.full());
  step(a, 2, ta);  // all into the next rollout
  take();
  ASSERT_EQ(batch.num_samples(), 10);
  EXPECT_EQ(buffer.current_samples(), 2);
  // Every stored step is learned from once: the learned ones and the ones still cached are the
  // stored ones, without a repeat.
  std::multiset<std::pair<int, int>> seen = learned;
  for (int s = 0; s < buffer.num_slots(); ++s)
    for (int k = 0; k < buffer.cache(s).size(); ++k) {
      seen.insert({slot_of(buffer.cache(s).obs()(0, k)), time_of(buffer.cache(s).obs()(0, k))});
    }
  EXPECT_EQ(seen, stored);
  EXPECT_EQ(learned.size(), 30u);
  EXPECT_EQ(stored.size(), 32u);
  for (const auto& x : learned) EXPECT_EQ(learned.count(x), 1u);
}

TEST(SampleRolloutBuffer, ACutMarksTheLastStoredStepOfItsSlotsOnly) {
  SampleRolloutBuffer buffer(100, kObs, kAct, 4);
  buffer.add_slots(2);
  buffer.add_slots(2);
  for (int t = 1; t <= 3; ++t) {
    const ScriptedStep s(0, 4, t);
    buffer.add(0, s.obs, s.actions, s.log_prob, s.rewards, s.terminated, s.truncated, s.next_obs);
  }
  buffer.cut(2, 2);
  for (int s = 0; s < 4; ++s) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(buffer.cache(s).truncated()(k), s >= 2 && k == 2 ? 1.0 : 0.0) << s << " " << k;
    }
  }
  EXPECT_THROW(buffer.cut(3, 2), std::invalid_argument);
  const ScriptedStep wide(3, 2, 4);
  EXPECT_THROW(buffer.add(3, wide.obs, wide.actions, wide.log_prob, wide.rewards, wide.terminated,
                          wide.truncated, wide.next_obs),
               std::invalid_argument);
  EXPECT_EQ(buffer.current_samples(), 12);  // the refused step stored nothing
}

// The reference for blocks in strict alternation: two blocks of N stepping A, B, A, B, ... give
// the steps a lockstep rollout of 2N environments holds, re-laid slot by slot, and GAE over the
// cut segments gives the lockstep advantages bit for bit (the cut at a segment's end is the end
// of a fixed-length rollout).
TEST(SampleRolloutBuffer, StrictAlternationIsTheLockstepRolloutRelaidWithItsAdvantages) {
  constexpr int kN = 3, kSteps = 5;
  SampleRolloutBuffer blocks(2L * kN * kSteps, kObs, kAct, 2);
  blocks.add_slots(kN);
  blocks.add_slots(kN);
  RolloutBuffer lockstep(kSteps, 2 * kN, kObs, kAct);
  Rng rng(5);
  for (int t = 0; t < kSteps; ++t) {
    ScriptedStep s(0, 2 * kN, t);
    for (int i = 0; i < 2 * kN; ++i) {
      s.rewards(i) = rng.normal();
      s.terminated(i) = (t + i) % 4 == 3 ? 1.0 : 0.0;
      s.truncated(i) = (t * i) % 5 == 4 ? 1.0 : 0.0;
    }
    lockstep.add(s.obs, s.actions, s.log_prob, s.rewards, s.terminated, s.truncated, s.next_obs);
    for (int half = 0; half < 2; ++half) {
      const auto cols = [&](const auto& m) { return m.middleCols(half * kN, kN).eval(); };
      const auto segs = [&](const Vector& v) { return Vector(v.segment(half * kN, kN)); };
      blocks.add(half * kN, cols(s.obs), cols(s.actions), segs(s.log_prob), segs(s.rewards),
                 segs(s.terminated), segs(s.truncated), cols(s.next_obs));
    }
  }
  ASSERT_TRUE(blocks.full());
  RolloutBuffer batch(1, 1, kObs, kAct);
  blocks.take(batch);
  ASSERT_EQ(batch.num_samples(), lockstep.num_samples());
  // Values: any function of the observation, the same for both layouts.
  const auto value_of = [](double o, double shift) { return std::sin(0.01 * o + shift); };
  Vector v_lock(lockstep.num_samples()), nv_lock(lockstep.num_samples());
  Vector v_blk(batch.num_samples()), nv_blk(batch.num_samples());
  for (int k = 0; k < lockstep.num_samples(); ++k) {
    v_lock(k) = value_of(lockstep.obs()(0, k), 0.0);
    nv_lock(k) = value_of(lockstep.next_obs()(0, k), 0.0);
    v_blk(k) = value_of(batch.obs()(0, k), 0.0);
    nv_blk(k) = value_of(batch.next_obs()(0, k), 0.0);
  }
  Vector adv_lock, ret_lock, adv_blk, ret_blk;
  const int samples = lockstep.num_samples();
  compute_gae(lockstep.rewards().head(samples), v_lock, nv_lock,
              lockstep.terminated().head(samples), lockstep.truncated().head(samples), 2 * kN, 0.99,
              0.95, adv_lock, ret_lock);
  compute_gae(batch.rewards().head(samples), v_blk, nv_blk, batch.terminated().head(samples),
              batch.truncated().head(samples), 1, 0.99, 0.95, adv_blk, ret_blk);
  for (int slot = 0; slot < 2 * kN; ++slot) {
    for (int t = 0; t < kSteps; ++t) {
      const int k_lock = t * 2 * kN + slot, k_blk = slot * kSteps + t;
      ASSERT_EQ(batch.obs()(0, k_blk), lockstep.obs()(0, k_lock));
      EXPECT_EQ(batch.log_prob()(k_blk), lockstep.log_prob()(k_lock));
      EXPECT_EQ(batch.rewards()(k_blk), lockstep.rewards()(k_lock));
      EXPECT_EQ(adv_blk(k_blk), adv_lock(k_lock)) << slot << " " << t;
      EXPECT_EQ(ret_blk(k_blk), ret_lock(k_lock)) << slot << " " << t;
    }
  }
}

// --- PpoAgent and OnlineTrainer with blocks ---------------------------------------------------

// Block A (3 envs) steps three times per step of block B (5 envs): every update has exactly
// 2,048 samples, each block's share is what it gave, and the steps that pass the count are
// learned from in the next update, with the log-probabilities of the policy that chose them.
TEST(MultiBlock, UnequalSpeedsGiveExactlyTheConfiguredBatchAndEachBlockItsShare) {
  OnlineTrainer trainer(make_agent(block_config(20000)), 0);
  const int a = trainer.add_block(3), b = trainer.add_block(5);
  ScriptedSim sim_a(3, 1), sim_b(5, 2);
  ASSERT_NE(trainer.step(a, sim_a.reset_view()).actions, nullptr);
  ASSERT_NE(trainer.step(b, sim_b.reset_view()).actions, nullptr);
  const PpoAgent& agent = trainer.agent();
  long given_a = 0, given_b = 0;  // samples each block gave to the rollout being collected
  long observed = 0, learned = 0, carried_total = 0;
  int updates = 0;
  for (int round = 0; updates < 3; ++round) {
    for (int k = 0; k < 4 && updates < 3; ++k) {
      const int block = k < 3 ? a : b;
      ScriptedSim& sim = block == a ? sim_a : sim_b;
      const long room = 2048 - agent.learnable_samples();
      const long into_rollout = std::min<long>(room, sim.n);
      const bool predicted = trainer.next_step_updates(block);
      // The policy that chooses the pending actions of this block, before any update.
      const GaussianPolicy before = agent.policy();
      const StepOutcome& out = trainer.step(block, sim.next());
      observed += sim.n;
      (block == a ? given_a : given_b) += into_rollout;
      EXPECT_EQ(predicted, out.update != nullptr);
      if (!out.update) continue;
      ++updates;
      EXPECT_EQ(out.update->samples, 2048);
      learned += out.update->samples;
      given_a = given_b = 0;
      // This block's columns beyond the count are the next rollout's first samples, stored with
      // the log-probabilities of `before`.
      const long carried = sim.n - into_rollout;
      carried_total += carried;
      EXPECT_EQ(agent.learnable_samples(), carried);
      const SampleRolloutBuffer& caches = agent.sample_caches();
      const int first = agent.block_first_slot(block);
      for (int i = 0; i < sim.n; ++i) {
        const RolloutBuffer& cache = caches.cache(first + i);
        ASSERT_EQ(cache.size(), i < into_rollout ? 0 : 1) << i;
        if (cache.size() == 0) continue;
        Matrix mean;
        Vector old_lp, new_lp;
        MlpCache mc;
        PolicyScratch ps;
        const Matrix obs = cache.obs().leftCols(1);
        before.mean(obs, mean, mc);
        before.log_prob(mean, cache.actions().leftCols(1), old_lp, ps);
        agent.policy().mean(obs, mean, mc);
        agent.policy().log_prob(mean, cache.actions().leftCols(1), new_lp, ps);
        EXPECT_NEAR(cache.log_prob()(0), old_lp(0), 1e-12);
        EXPECT_GT(std::abs(cache.log_prob()(0) - new_lp(0)), 1e-9);  // the update changed it
      }
      given_a = block == a ? carried : 0;
      given_b = block == b ? carried : 0;
    }
    if (updates == 0 && round == 100) {
      // Shares mid-rollout: each block's slots hold what it gave.
      long in_a = 0, in_b = 0;
      for (int i = 0; i < 3; ++i) in_a += agent.sample_caches().current_steps(i);
      for (int i = 0; i < 5; ++i) in_b += agent.sample_caches().current_steps(3 + i);
      EXPECT_EQ(in_a, given_a);
      EXPECT_EQ(in_b, given_b);
      EXPECT_EQ(in_a, 101 * 3 * 3);  // three steps of A per round
      EXPECT_EQ(in_b, 101 * 5);
    }
  }
  EXPECT_GT(carried_total, 0);  // some message passed the count (2,048 = 146 x 14 + 4)
  EXPECT_EQ(agent.env_steps(), observed);
  EXPECT_EQ(learned + agent.learnable_samples(), observed);  // every step once
  EXPECT_EQ(agent.gradient_steps(), 3 * 4);                  // 2,048 / 512 per update
}

// A block whose simulator drops out: its episodes in progress are cut as truncated, its pending
// actions forgotten, its answers refused; it comes back as a new session whose first stored step
// starts from the new observations, and its episodes count from there.
TEST(MultiBlock, ADroppedBlockIsCutAndRejoinsAsANewSessionWithoutMixingThem) {
  PpoConfig c = block_config(100000);
  c.obs_norm = false;  // stored observations are the raw ones
  OnlineTrainer trainer(make_agent(c), 0);
  const int a = trainer.add_block(2), b = trainer.add_block(3);
  ScriptedSim sim_a(2, 1), sim_b(3, 2);
  trainer.step(a, sim_a.reset_view());
  trainer.step(b, sim_b.reset_view());
  for (int t = 0; t < 3; ++t) {
    trainer.step(a, sim_a.next());
    trainer.step(b, sim_b.next());
  }
  const PpoAgent& agent = trainer.agent();
  const SampleRolloutBuffer& caches = agent.sample_caches();
  const Matrix old_next_0 = caches.cache(0).next_obs().col(2);
  const Matrix old_next_1 = caches.cache(1).next_obs().col(2);
  trainer.drop_block(a);
  EXPECT_FALSE(agent.block_active(a));
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(caches.cache(i).truncated()(2), 1.0) << "env " << i << " of the dropped block";
  }
  for (int i = 2; i < 5; ++i) EXPECT_EQ(caches.cache(i).truncated()(2), 0.0) << i;
  // Its running returns restart (the next session's rewards are scaled from 0), B's go on.
  const Vector& returns = agent.reward_scaler().discounted_returns();
  EXPECT_EQ(returns.head(2), Vector::Zero(2));
  EXPECT_GT(returns.tail(3).cwiseAbs().minCoeff(), 0.0);
  // The dropped session's answer is refused and stores nothing.
  const long stored = agent.learnable_samples();
  EXPECT_THROW(trainer.step(a, sim_a.next()), std::logic_error);
  EXPECT_EQ(agent.learnable_samples(), stored);
  // B goes on; A comes back as a new session.
  for (int t = 0; t < 2; ++t) trainer.step(b, sim_b.next());
  ScriptedSim fresh_a(2, 99);
  const EnvStepView reset = fresh_a.reset_view();
  const Matrix first_obs = ConstMatrixMap(reset.observations, kObs, 2);
  trainer.step(a, reset);
  EXPECT_TRUE(agent.block_active(a));
  // Env 0 of the new session ends its first episode at its step 5: length 5, not 8.
  int seen = 0;
  for (int t = 0; t < 5; ++t) {
    const StepOutcome& out = trainer.step(a, fresh_a.next());
    for (const EpisodeSummary& e : out) {
      if (e.env != 0) continue;
      ++seen;
      EXPECT_EQ(e.block, a);
      EXPECT_EQ(e.length, 5);
      EXPECT_DOUBLE_EQ(e.episode_return, 5.0);
      EXPECT_TRUE(e.terminated);
    }
  }
  EXPECT_EQ(seen, 1);
  for (int i = 0; i < 2; ++i) {
    const RolloutBuffer& cache = caches.cache(i);
    ASSERT_EQ(cache.size(), 8);
    // The old session's last step: cut, bootstrapping from the old session's next observation.
    EXPECT_EQ(cache.truncated()(2), 1.0);
    EXPECT_EQ(Matrix(cache.next_obs().col(2)), i == 0 ? old_next_0 : old_next_1);
    // The new session's first step starts from its reset observation.
    EXPECT_EQ(cache.obs().col(3), first_obs.col(i)) << i;
    EXPECT_NE(cache.obs().col(3), cache.next_obs().col(2)) << i;
  }
  // A's cut episodes were not reported; B's env 0 ended at its step 5, A's new env 0 at 5.
  EXPECT_EQ(trainer.episodes(), 2);

  // A new session of B without a drop (its simulator restarted): the same cut.
  trainer.step(b, sim_b.next());
  ASSERT_EQ(caches.cache(2).size(), 6);
  EXPECT_EQ(caches.cache(2).truncated()(5), 0.0);  // B's envs 0 and 2 are mid-episode at step 6
  EXPECT_EQ(caches.cache(4).truncated()(5), 0.0);
  trainer.step(b, sim_b.reset_view());
  for (int i = 2; i < 5; ++i) EXPECT_EQ(caches.cache(i).truncated()(5), 1.0) << i;
  EXPECT_EQ(agent.reward_scaler().discounted_returns().tail(3), Vector::Zero(3));
  EXPECT_NE(agent.reward_scaler().discounted_returns().head(2), Vector::Zero(2));
}

// Two blocks in strict alternation are deterministic given the arrival order: two runs agree
// bit for bit through several updates; another order gives another run.
TEST(MultiBlock, StrictAlternationIsBitIdenticalGivenTheArrivalOrder) {
  const auto run = [](bool b_first) {
    OnlineTrainer trainer(make_agent(block_config(3 * 2048 + 100)), 0);
    const int a = trainer.add_block(4), b = trainer.add_block(4);
    ScriptedSim sim_a(4, 1), sim_b(4, 2);
    std::vector<Matrix> actions;
    std::vector<double> losses;
    const auto take = [&](const StepOutcome& out) {
      if (out.actions) actions.push_back(*out.actions);
      if (out.update) losses.push_back(out.update->policy_loss);
    };
    if (b_first) take(trainer.step(b, sim_b.reset_view()));
    take(trainer.step(a, sim_a.reset_view()));
    if (!b_first) take(trainer.step(b, sim_b.reset_view()));
    while (!trainer.finished()) {
      take(trainer.step(a, sim_a.next()));
      if (!trainer.finished()) take(trainer.step(b, sim_b.next()));
    }
    return std::make_tuple(actions, losses, serialized(trainer.agent()));
  };
  const auto [actions1, losses1, state1] = run(false);
  const auto [actions2, losses2, state2] = run(false);
  ASSERT_EQ(losses1.size(), 4u);  // three full rollouts and the budget's remainder
  EXPECT_EQ(losses1, losses2);
  ASSERT_EQ(actions1.size(), actions2.size());
  for (std::size_t k = 0; k < actions1.size(); ++k) ASSERT_EQ(actions1[k], actions2[k]) << k;
  EXPECT_EQ(state1, state2);
  const auto [actions3, losses3, state3] = run(true);
  EXPECT_NE(state1, state3);
}

// A learner with blocks saves the learner state in format 2's layout (not its blocks, caches or
// running returns); the file resumes a learner in lockstep mode, which takes any number of
// blocks (each a new session) or the lockstep stream, with the counters and statistics saved.
TEST(MultiBlock, ACheckpointHoldsTheLearnerAndResumesWithAnyNumberOfBlocks) {
  OnlineTrainer trainer(make_agent(block_config(40000)), 0);
  const int a = trainer.add_block(4), b = trainer.add_block(2);
  ScriptedSim sim_a(4, 1), sim_b(2, 2);
  trainer.step(a, sim_a.reset_view());
  trainer.step(b, sim_b.reset_view());
  while (trainer.agent().updates() < 1 || trainer.agent().learnable_samples() < 300) {
    trainer.step(a, sim_a.next());
    trainer.step(b, sim_b.next());
  }
  const PpoAgent& saved = trainer.agent();
  const std::string bytes = serialized(saved);
  BinaryReader in(bytes, "in memory");
  PpoAgent loaded = PpoAgent::deserialize(in, kCheckpointFormatVersion);
  EXPECT_TRUE(in.at_end());
  EXPECT_FALSE(loaded.multi_block());
  EXPECT_EQ(serialized(loaded), bytes);  // the same learner, written the same way
  EXPECT_EQ(loaded.env_steps(), saved.env_steps());
  EXPECT_EQ(loaded.updates(), 1);
  EXPECT_EQ(loaded.reward_scaler().discounted_returns(), Vector::Zero(8));
  EXPECT_EQ(loaded.obs_normalizer().stats().count(), saved.obs_normalizer().stats().count());
  EXPECT_EQ(loaded.reward_scaler().stats().var(), saved.reward_scaler().stats().var());
  EXPECT_EQ(loaded.learnable_samples(), 0);  // the partial rollout is not saved, as in lockstep

  // Through a file, resumed with three blocks of other sizes: the next update is the configured
  // 2,048 samples again, counted on from the saved steps.
  const std::string path = ::testing::TempDir() + "multi_block_resume.ckpt";
  save_checkpoint(path, saved);
  OnlineTrainer resumed(load_checkpoint(path).agent, 0);
  std::remove(path.c_str());
  std::vector<ScriptedSim> sims{ScriptedSim(1, 5), ScriptedSim(3, 6), ScriptedSim(5, 7)};
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(resumed.add_block(sims[static_cast<std::size_t>(k)].n), k);
    resumed.step(k, sims[static_cast<std::size_t>(k)].reset_view());
  }
  const long start = resumed.agent().env_steps();
  EXPECT_EQ(start, saved.env_steps());
  long samples = 0;
  for (int t = 0; samples == 0; ++t) {
    const int k = t % 3;
    const StepOutcome& out = resumed.step(k, sims[static_cast<std::size_t>(k)].next());
    if (out.update) samples = out.update->samples;
  }
  EXPECT_EQ(samples, 2048);
  EXPECT_EQ(resumed.agent().updates(), 2);

  // The same file resumes the lockstep stream of 8 environments, and the blocks' learner then
  // refuses blocks no more than a fresh one does: both are the format's learner.
  BinaryReader again(bytes, "in memory");
  OnlineTrainer lockstep(PpoAgent::deserialize(again, kCheckpointFormatVersion), 0);
  ScriptedSim sim8(8, 3);
  ASSERT_NE(lockstep.step(0, sim8.reset_view()).actions, nullptr);
  EXPECT_EQ(lockstep.step(0, sim8.next()).actions->cols(), 8);
  EXPECT_THROW(lockstep.add_block(2), std::logic_error);  // its lockstep stream has started
}

// The first added block replaces the learner's own block 0 (its 8 lockstep environments): block
// 0 is then the added one, of its own size. Block 0 cannot be replaced once it has started.
TEST(MultiBlock, RefusesBlocksWithEpisodeRolloutsAndAddedBlocksReplaceBlockZero) {
  PpoConfig episodes = block_config(1000);
  episodes.rollout_episodes = 4;
  PpoAgent by_episodes = make_agent(episodes);
  EXPECT_THROW(by_episodes.add_block(2), std::invalid_argument);
  PpoAgent agent = make_agent(block_config(1000));
  EXPECT_THROW(agent.add_block(0), std::invalid_argument);
  EXPECT_THROW(agent.add_block(2049), std::invalid_argument);  // more envs than samples
  EXPECT_EQ(agent.num_blocks(), 1);
  EXPECT_EQ(agent.block_envs(0), 8);
  EXPECT_FALSE(agent.multi_block());
  const int a = agent.add_block(2);
  EXPECT_EQ(a, 0);
  EXPECT_EQ(agent.num_blocks(), 1);
  EXPECT_EQ(agent.block_envs(0), 2);
  EXPECT_TRUE(agent.multi_block());
  EXPECT_THROW(agent.reset(0, Matrix::Zero(kObs, 8)), std::invalid_argument);  // 2 envs now
  EXPECT_THROW(agent.act(a), std::logic_error);                                // no stream yet
  EXPECT_THROW(agent.act(a + 1), std::out_of_range);
  agent.reset(a, Matrix::Zero(kObs, 2));
  agent.act(a);
  EXPECT_THROW(agent.act(a), std::logic_error);  // pending
  EXPECT_THROW(agent.observe(a, Vector::Zero(3), Vector::Zero(3), Vector::Zero(3),
                             Matrix::Zero(kObs, 3), Matrix::Zero(kObs, 3)),
               std::invalid_argument);
  EXPECT_EQ(agent.learnable_samples(), 0);
  EXPECT_TRUE(agent.block_pending(a));
  PpoAgent started = make_agent(block_config(1000));
  started.reset(0, Matrix::Zero(kObs, 8));
  EXPECT_THROW(started.add_block(2), std::logic_error);  // block 0's stream has started
}

// Each block's environments keep a running discounted return of their own: the returns and the
// scale are those of one scaler fed each block's columns in the order they arrived.
TEST(RewardScaler, ABlockScalesItsOwnEnvironmentsAndRestartsTheirReturns) {
  RewardScaler blocks(0, 0.9, true);
  EXPECT_EQ(blocks.add_envs(2), 0);
  EXPECT_EQ(blocks.add_envs(3), 2);
  RewardScaler reference_a(2, 0.9, true), reference_b(3, 0.9, true);
  RunningMeanStd stats(1);
  Rng rng(3);
  for (int t = 0; t < 20; ++t) {
    const bool a = t % 3 != 2;
    const int first = a ? 0 : 2, n = a ? 2 : 3;
    Vector r(n), done = Vector::Zero(n);
    for (int i = 0; i < n; ++i) r(i) = rng.normal();
    if (t % 7 == 6) done(0) = 1.0;
    RewardScaler& ref = a ? reference_a : reference_b;
    ref.discounted_returns() = ref.discounted_returns() * 0.9 + r;
    stats.update(ConstMatrixMap(ref.discounted_returns().data(), 1, n));
    Vector expected = r / std::sqrt(stats.var()(0) + 1e-8);
    ref.discounted_returns() = (done.array() > 0.5).select(0.0, ref.discounted_returns());
    blocks.scale(first, r, done);
    EXPECT_EQ(r, expected) << t;
    EXPECT_EQ(Vector(blocks.discounted_returns().segment(first, n)), ref.discounted_returns());
  }
  Vector r(3);
  EXPECT_THROW(blocks.scale(3, r, Vector::Zero(3)), std::invalid_argument);
}

// The usual judge of InvertedPendulum (trainer.test): the recommended settings, 60,000 steps, the
// deterministic policy's mean return over 5 fresh episodes >= 950. Here from two pools of 3 and 5
// environments (8, as configured) as two blocks, in an order drawn at random (block A about
// twice as often as B), so that the rollouts hold unequal shares and messages pass the count.
TEST(MultiBlock, LearnsInvertedPendulumFromTwoInterleavedPools) {
  PpoConfig c;  // config/base.yaml and config/InvertedPendulum.yaml
  c.method = ClipMethod::kPpos;
  c.eps = 0.2;
  c.learning_rate = 3e-4;
  c.lr_decay = true;
  c.gamma = 0.99;
  c.gae_lambda = 0.95;
  c.minibatch_size = 64;
  c.repeat = 10;
  c.num_envs = 8;
  c.rollout_steps = 256;
  c.actor_hidden = {64, 64};
  c.critic_hidden = {64, 64};
  c.activation = Activation::kTanh;
  c.initial_log_std = -0.5;
  c.vf_coef = 0.25;
  c.ent_coef = 0.0;
  c.max_grad_norm = 0.5;
  c.total_steps = 60000;
  c.seed = 0;
  ppos::envs::EnvPool pool_a("InvertedPendulum", 3, 1, 0), pool_b("InvertedPendulum", 5, 1, 1);
  const int d = pool_a.obs_dim();
  const ppos::envs::Task& task = pool_a.task(0);
  OnlineTrainer trainer(
      PpoAgent(c, d, task.act_dim(), Eigen::Map<const Vector>(task.action_low().data(), 1),
               Eigen::Map<const Vector>(task.action_high().data(), 1)),
      0);
  struct Sim {
    ppos::envs::EnvPool& pool;
    ppos::envs::StepBatch batch;
    const Matrix* actions = nullptr;
  };
  std::vector<Sim> sims{{pool_a, {}, nullptr}, {pool_b, {}, nullptr}};
  for (int k = 0; k < 2; ++k) {
    Sim& s = sims[static_cast<std::size_t>(k)];
    ASSERT_EQ(trainer.add_block(s.pool.num_envs()), k);
    s.batch.obs.resize(static_cast<std::size_t>(s.pool.num_envs() * d));
    s.pool.reset(s.batch.obs.data());
    EnvStepView v;
    v.is_reset = true;
    v.observations = s.batch.obs.data();
    const StepOutcome& out = trainer.step(k, v);
    s.actions = out.actions;
  }
  Rng order(17);
  long steps[2] = {0, 0}, carried_updates = 0;
  while (!trainer.finished()) {
    const int k = order.uniform_index(3) < 2 ? 0 : 1;
    Sim& s = sims[static_cast<std::size_t>(k)];
    s.pool.step(s.actions->data(), s.batch);
    EnvStepView v;
    v.observations = s.batch.obs.data();
    v.rewards = s.batch.reward.data();
    v.terminated = s.batch.terminated.data();
    v.truncated = s.batch.truncated.data();
    v.final_observations = s.batch.final_obs.data();
    const StepOutcome& out = trainer.step(k, v);
    ++steps[k];
    if (out.update && trainer.agent().learnable_samples() > 0) ++carried_updates;
    if (out.update && !out.finished) {
      EXPECT_EQ(out.update->samples, 2048);
    }
    s.actions = out.actions;
  }
  EXPECT_GT(steps[0], steps[1] * 3 / 2);  // unequal shares
  EXPECT_GT(carried_updates, 0);
  DeterministicPolicy policy(trainer.agent());
  auto eval = ppos::envs::make_task("InvertedPendulum");
  std::vector<double> obs(static_cast<std::size_t>(d));
  double total = 0.0;
  for (int e = 0; e < 5; ++e) {
    eval->seed(static_cast<std::uint64_t>(1000 + e));
    eval->reset(obs.data());
    for (bool done = false; !done;) {
      const std::vector<double> action = policy.act(obs);
      const ppos::envs::StepOutcome out = eval->step(action.data(), 1, obs.data());
      total += out.reward;
      done = out.terminated || out.truncated;
    }
  }
  RecordProperty("mean_return", std::to_string(total / 5));
  EXPECT_GE(total / 5, 950.0) << "after " << trainer.agent().env_steps() << " steps";
}

// An episode's mean entropy is that of the policies that chose its actions: for a block whose
// actions were pending while another block's step ran an update, the policy before it.
TEST(MultiBlock, AnEpisodeCountsTheEntropyOfThePoliciesThatChoseItsActions) {
  PpoConfig c = block_config(20000);
  c.rollout_steps = 8;     // 64 samples: an update every 3 rounds
  c.learning_rate = 0.05;  // log_std moves visibly at each update
  c.lr_decay = false;
  OnlineTrainer trainer(make_agent(c), 0);
  const int a = trainer.add_block(1), b = trainer.add_block(7);
  ScriptedSim sim_a(1, 1), sim_b(7, 2);
  trainer.step(a, sim_a.reset_view());
  std::vector<double> chosen{trainer.agent().policy().entropy()};  // A's pending action's
  trainer.step(b, sim_b.reset_view());
  int checked = 0, updates_while_pending = 0;
  while (checked < 10) {
    const StepOutcome& out = trainer.step(a, sim_a.next());
    for (const EpisodeSummary& e : out) {
      if (e.block != a) continue;
      ASSERT_EQ(e.length, 5);
      double sum = 0.0;
      for (std::size_t k = chosen.size() - 5; k < chosen.size(); ++k) sum += chosen[k];
      EXPECT_DOUBLE_EQ(e.mean_entropy, sum / 5.0);
      ++checked;
    }
    chosen.push_back(trainer.agent().policy().entropy());  // chose A's next action
    // B's step completes the round of 8 samples: it updates while A's action is pending.
    if (trainer.step(b, sim_b.next()).update) ++updates_while_pending;
  }
  EXPECT_EQ(updates_while_pending, 6);  // 50 rounds of 8 samples, 64 per rollout
}
