// Updates on several threads: the same bits as on one (see PpoAgent::set_update_threads()).

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/core/binary_io.hpp"
#include "ppos/core/linear_quadratic_regulator.hpp"
#include "ppos/core/ppo_agent.hpp"
#include "ppos/core/thread_team.hpp"

using namespace ppos::core;

namespace {

// The default networks (2 x 64 tanh) and minibatches of several chunks (kLossChunkSamples), a
// rollout of several value pieces (kValueChunkSamples) and a last minibatch that is shorter.
PpoConfig threaded_config() {
  PpoConfig c;
  c.num_envs = 4;
  c.rollout_steps = 150;  // 600 samples: 9 minibatches of 64 and one of 24; 3 value pieces
  c.repeat = 2;
  c.minibatch_size = 64;
  c.actor_hidden = {64, 64};
  c.critic_hidden = {64, 64};
  c.activation = Activation::kTanh;
  c.total_steps = 6000;
  c.seed = 5;
  return c;
}

std::string trained_bytes(int threads) {
  PpoAgent agent(threaded_config(), 2, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0));
  agent.set_update_threads(threads);
  EXPECT_EQ(agent.update_threads(), threads);
  train_on_lqr(agent, 2400);  // 4 updates
  EXPECT_EQ(agent.updates(), 4);
  BinaryWriter out;
  agent.serialize(out);
  return out.bytes();
}

}  // namespace

TEST(UpdateThreads, OneAndTwoThreadsGiveBitIdenticalCheckpoints) {
  const std::string one = trained_bytes(1);
  // (Compared as booleans: gtest would print both checkpoints' bytes.)
  EXPECT_TRUE(trained_bytes(2) == one) << "the checkpoints of 1 and 2 threads differ";
  // More threads than a minibatch has chunks.
  EXPECT_TRUE(trained_bytes(3) == one) << "the checkpoints of 1 and 3 threads differ";
}

TEST(UpdateThreads, TheCountIsNoSettingOfTheLearner) {
  PpoAgent agent(threaded_config(), 2, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0));
  BinaryWriter before;
  agent.serialize(before);
  agent.set_update_threads(2);
  BinaryWriter after;
  agent.serialize(after);
  EXPECT_EQ(after.bytes(), before.bytes());
  const PpoAgent copy = agent;  // a copy has threads of its own, as many
  EXPECT_EQ(copy.update_threads(), 2);
  EXPECT_THROW(agent.set_update_threads(0), std::invalid_argument);
  EXPECT_EQ(agent.update_threads(), 2);
}

TEST(ThreadTeam, RunsEveryTaskOnceWhateverItsSize) {
  for (int threads : {1, 2, 3}) {
    ThreadTeam team(threads);
    EXPECT_EQ(team.size(), threads);
    for (int tasks : {0, 1, 2, 7}) {
      std::vector<std::atomic<int>> runs(static_cast<std::size_t>(tasks));
      for (int job = 0; job < 50; ++job) {
        team.run(tasks, [&](int t) { runs[static_cast<std::size_t>(t)].fetch_add(1); });
      }
      for (int t = 0; t < tasks; ++t) EXPECT_EQ(runs[static_cast<std::size_t>(t)].load(), 50);
    }
  }
  EXPECT_THROW(ThreadTeam(0), std::invalid_argument);
}

TEST(ThreadTeam, RethrowsTheFailureOfTheLowestTaskAfterAllEnded) {
  ThreadTeam team(2);
  std::atomic<int> ended{0};
  try {
    team.run(6, [&](int t) {
      ended.fetch_add(1);
      if (t == 3 || t == 4) throw std::runtime_error("task " + std::to_string(t));
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "task 3");
  }
  EXPECT_EQ(ended.load(), 6);
  // The team goes on working.
  std::atomic<int> runs{0};
  team.run(4, [&](int) { runs.fetch_add(1); });
  EXPECT_EQ(runs.load(), 4);
}
