// Scripted runs whose every number is pinned: the FNV-1a hash of the learner's serialized state
// and of every action after runs in lockstep (fixed-length rollouts), with whole-episode
// rollouts and with two interleaved blocks. The hashes were recorded with the code of before
// the stream driver (commit 4679de3), so a refactoring that changes a single bit of a seed's
// run (an RNG draw in another order, a sample stored elsewhere) fails here. A change that is
// meant to change the numbers updates them, and says so.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "ppos/core/binary_io.hpp"
#include "ppos/core/online_trainer.hpp"
#include "ppos/core/rng.hpp"

using namespace ppos::core;

namespace {

constexpr int kObs = 3, kAct = 2;

struct Fnv {
  std::uint64_t h = 1469598103934665603ULL;
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  }
  void add(const Matrix& m) { add(m.data(), sizeof(double) * static_cast<std::size_t>(m.size())); }
  void add(const std::string& s) { add(s.data(), s.size()); }
};

/// A synthetic simulator of `n` environments: random observations, rewards from the actions,
/// env i's episodes end every 7 + 3 i steps (even envs terminate, odd ones are truncated).
struct Sim {
  int n;
  std::vector<double> obs, final_obs, rewards;
  std::vector<std::uint8_t> terminated, truncated;
  Rng rng;
  long t = 0;

  Sim(int num_envs, std::uint64_t seed)
      : n(num_envs),
        obs(static_cast<std::size_t>(n * kObs)),
        final_obs(obs.size()),
        rewards(static_cast<std::size_t>(n)),
        terminated(static_cast<std::size_t>(n)),
        truncated(static_cast<std::size_t>(n)),
        rng(seed) {}

  EnvStepView reset_view() {
    for (double& x : obs) x = rng.normal();
    EnvStepView v;
    v.is_reset = true;
    v.observations = obs.data();
    return v;
  }

  EnvStepView next(const Matrix& actions) {
    ++t;
    for (int i = 0; i < n; ++i) {
      double reward = 0.0;
      for (int k = 0; k < kObs; ++k) {
        const std::size_t j = static_cast<std::size_t>(i * kObs + k);
        final_obs[j] = 0.9 * obs[j] + 0.1 * actions(k % kAct, i) + 0.05 * rng.normal();
        obs[j] = final_obs[j];
        reward -= final_obs[j] * final_obs[j];
      }
      rewards[static_cast<std::size_t>(i)] = reward;
      const bool done = t % (7 + 3 * i) == 0;
      terminated[static_cast<std::size_t>(i)] = done && i % 2 == 0;
      truncated[static_cast<std::size_t>(i)] = done && i % 2 == 1;
      if (done) {
        for (int k = 0; k < kObs; ++k) obs[static_cast<std::size_t>(i * kObs + k)] = rng.normal();
      }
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

PpoConfig config(int rollout_episodes) {
  PpoConfig c;
  c.num_envs = 4;
  c.rollout_steps = 50;
  c.rollout_episodes = rollout_episodes;
  c.repeat = 2;
  c.minibatch_size = 64;
  c.actor_hidden = {16};
  c.critic_hidden = {16};
  c.total_steps = 1000;
  c.seed = 11;
  return c;
}

PpoAgent agent(const PpoConfig& c) {
  return PpoAgent(c, kObs, kAct, Vector::Constant(kAct, -1.0), Vector::Constant(kAct, 1.0));
}

std::string state_of(const PpoAgent& a) {
  BinaryWriter out;
  a.serialize(out);
  return out.bytes();
}

/// Runs one stream of 4 environments to the end of the budget; hashes actions and state.
std::uint64_t lockstep_run(int rollout_episodes) {
  OnlineTrainer trainer(agent(config(rollout_episodes)), 0, EpochSchedule{4, 0});
  Sim sim(4, 5);
  Fnv fnv;
  const StepOutcome* out = &trainer.step(0, sim.reset_view());
  while (!out->finished) {
    fnv.add(*out->actions);
    out = &trainer.step(0, sim.next(*out->actions));
  }
  fnv.add(state_of(trainer.agent()));
  return fnv.h;
}

/// Two blocks of 3 and 1 environments, the second stepping every third turn.
std::uint64_t blocks_run() {
  OnlineTrainer trainer(agent(config(0)), 0, EpochSchedule{4, 0});
  const int a = trainer.add_block(3), b = trainer.add_block(1);
  Sim sim_a(3, 5), sim_b(1, 6);
  Fnv fnv;
  Matrix act_a = *trainer.step(a, sim_a.reset_view()).actions;
  Matrix act_b = *trainer.step(b, sim_b.reset_view()).actions;
  for (long turn = 0; !trainer.finished(); ++turn) {
    const bool b_turn = turn % 3 == 2;
    const StepOutcome& out =
        b_turn ? trainer.step(b, sim_b.next(act_b)) : trainer.step(a, sim_a.next(act_a));
    if (out.finished) break;
    fnv.add(*out.actions);
    (b_turn ? act_b : act_a) = *out.actions;
  }
  fnv.add(state_of(trainer.agent()));
  return fnv.h;
}

}  // namespace

TEST(GoldenBits, ScriptedRunsKeepEveryBitOfTheirActionsAndState) {
#ifndef PPOS_GOLDEN_ARITHMETIC
  GTEST_SKIP() << "the hashes are the default build's (Release, -march=x86-64-v3, no "
                  "sanitizers); this build's flags round otherwise";
#endif
  const std::uint64_t lockstep = lockstep_run(0), episodes = lockstep_run(3), blocks = blocks_run();
  std::printf("golden: lockstep %016llx episodes %016llx blocks %016llx\n",
              static_cast<unsigned long long>(lockstep), static_cast<unsigned long long>(episodes),
              static_cast<unsigned long long>(blocks));
  EXPECT_EQ(lockstep, 0x8eeccd43dea575a4ULL);
  EXPECT_EQ(episodes, 0x4081e7a3e343148eULL);
  EXPECT_EQ(blocks, 0xe2dfb2f61f6cce0bULL);
}
