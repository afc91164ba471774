// The per-step functions of training allocate nothing once warmed up: PpoAgent::act and
// observe, OnlineTrainer::step (steps that do not update), EnvPool::step and Task::step (the C++
// tasks and task files, randomised ones included, resets too).
//
// This binary replaces malloc and its relatives (operator new and Eigen both end in them) with
// counting forwards to glibc's allocator, so it runs apart from the other core tests.

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "ppos/core/online_trainer.hpp"
#include "ppos/core/rng.hpp"
#include "ppos/envs/env_pool.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/taskfile/task_file_loader.hpp"

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}

/// Counts the allocations of every thread from construction to stop().
class AllocationCounter {
 public:
  AllocationCounter() {
    g_allocations.store(0);
    g_counting.store(true);
  }
  ~AllocationCounter() { g_counting.store(false); }
  long stop() {
    g_counting.store(false);
    return g_allocations.load();
  }
};
}  // namespace

extern "C" {
void* malloc(std::size_t size) __THROW {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) __THROW {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* pointer, std::size_t size) __THROW {
  count();
  return __libc_realloc(pointer, size);
}
void* memalign(std::size_t alignment, std::size_t size) __THROW {
  count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) __THROW {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) __THROW {
  count();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}

using namespace ppos::core;

namespace {

constexpr int kEnvs = 4, kObs = 5, kAct = 2, kSteps = 60;

PpoConfig hot_path_config() {
  PpoConfig c;
  c.num_envs = kEnvs;
  c.rollout_steps = 200;  // no update within the counted steps
  c.actor_hidden = {16, 16};
  c.critic_hidden = {16};
  c.seed = 5;
  return c;
}

/// Observations, rewards and episode ends (env i every 5 + i steps) of `n` environments, all
/// preallocated.
struct Stream {
  explicit Stream(int n = kEnvs) : n(n) {}
  int n;
  Matrix obs = Matrix::Zero(kObs, n), final_obs = Matrix::Zero(kObs, n);
  Vector rewards = Vector::Zero(n), terminated = Vector::Zero(n), truncated = Vector::Zero(n);
  std::vector<std::uint8_t> terminated_flags = std::vector<std::uint8_t>(n, 0),
                            truncated_flags = std::vector<std::uint8_t>(n, 0);
  std::vector<double> terms = std::vector<double>(2 * n, 0.0);
  Rng rng{9};
  long t = 0;

  void next() {
    ++t;
    for (int k = 0; k < obs.size(); ++k) obs(k) = rng.normal();
    for (int k = 0; k < final_obs.size(); ++k) final_obs(k) = rng.normal();
    for (int i = 0; i < n; ++i) {
      rewards(i) = rng.normal();
      const bool done = t % (5 + i) == 0;
      terminated(i) = done && i % 2 == 0 ? 1.0 : 0.0;
      truncated(i) = done && i % 2 == 1 ? 1.0 : 0.0;
      terminated_flags[static_cast<std::size_t>(i)] = terminated(i) > 0.5;
      truncated_flags[static_cast<std::size_t>(i)] = truncated(i) > 0.5;
      terms[static_cast<std::size_t>(2 * i)] = rewards(i);
    }
  }

  EnvStepView view() const {
    EnvStepView v;
    v.observations = obs.data();
    v.rewards = rewards.data();
    v.terminated = terminated_flags.data();
    v.truncated = truncated_flags.data();
    v.final_observations = final_obs.data();
    v.reward_terms = terms.data();
    return v;
  }
};

}  // namespace

TEST(HotPathAllocations, PpoAgentActAndObserveAllocateNothing) {
  PpoAgent agent(hot_path_config(), kObs, kAct, Vector::Constant(kAct, -1.0),
                 Vector::Constant(kAct, 1.0));
  Stream s;
  agent.reset(0, s.obs);
  for (int k = 0; k < 10; ++k) {  // warm-up: scratch space takes its size
    agent.act(0);
    s.next();
    agent.observe(0, s.rewards, s.terminated, s.truncated, s.obs, s.final_obs);
  }
  AllocationCounter counter;
  for (int k = 0; k < kSteps; ++k) {
    agent.act(0);
    s.next();
    agent.observe(0, s.rewards, s.terminated, s.truncated, s.obs, s.final_obs);
  }
  EXPECT_EQ(counter.stop(), 0);
  EXPECT_EQ(agent.rollout_size(), 10 + kSteps);
}

TEST(HotPathAllocations, OnlineTrainerStepAllocatesNothingBetweenUpdates) {
  OnlineTrainer trainer(PpoAgent(hot_path_config(), kObs, kAct, Vector::Constant(kAct, -1.0),
                                 Vector::Constant(kAct, 1.0)),
                        /*num_reward_terms=*/2);
  long episodes = 0;
  double returns = 0.0;
  Stream s;
  EnvStepView reset = s.view();
  reset.is_reset = true;
  ASSERT_NE(trainer.step(0, reset).actions, nullptr);
  for (int k = 0; k < 10; ++k) {
    s.next();
    trainer.step(0, s.view());
  }
  AllocationCounter counter;
  for (int k = 0; k < kSteps; ++k) {
    s.next();
    const StepOutcome& out = trainer.step(0, s.view());
    for (const EpisodeSummary& e : out) {
      ++episodes;
      returns += e.episode_return;
    }
  }
  EXPECT_EQ(counter.stop(), 0);
  EXPECT_GT(episodes, 20);  // episode ends were among the counted steps
  EXPECT_EQ(trainer.agent().updates(), 0);
}

// Rollouts of whole episodes: the per-environment caches and the learner batch grow while the
// run warms up, then keep their size; the steps that do not update allocate nothing.
TEST(HotPathAllocations, OnlineTrainerStepOfEpisodeRolloutsAllocatesNothingBetweenUpdates) {
  PpoConfig c = hot_path_config();
  c.rollout_episodes = 12;  // an update about every 19 steps
  c.rollout_steps = 2;      // caches start small: they must grow during the warm-up
  c.total_steps = 1000000;
  OnlineTrainer trainer(
      PpoAgent(c, kObs, kAct, Vector::Constant(kAct, -1.0), Vector::Constant(kAct, 1.0)),
      /*num_reward_terms=*/2);
  Stream s;
  EnvStepView reset = s.view();
  reset.is_reset = true;
  ASSERT_NE(trainer.step(0, reset).actions, nullptr);
  for (int k = 0; k < 2000; ++k) {  // warm-up: over twice the episode ends' period (840 steps)
    s.next();
    trainer.step(0, s.view());
  }
  const long updates_before = trainer.agent().updates();
  long counted = 0, allocations = 0;
  for (int k = 0; k < 400; ++k) {
    s.next();
    if (trainer.next_step_updates(0)) {  // may update: not counted
      trainer.step(0, s.view());
      continue;
    }
    AllocationCounter counter;
    trainer.step(0, s.view());
    allocations += counter.stop();
    ++counted;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(counted, 200);
  EXPECT_GT(trainer.agent().updates(), updates_before + 10);  // the updates ran in between
}

// Blocks of unequal sizes stepped in turn (several simulators): each has scratch of its own and
// the per-slot caches grow during the warm-up, then the steps that do not update allocate
// nothing, the steps whose columns pass the rollout's count included.
TEST(HotPathAllocations, OnlineTrainerStepOfInterleavedBlocksAllocatesNothingBetweenUpdates) {
  PpoConfig c = hot_path_config();
  c.rollout_steps = 20;  // 80 samples: 28 per round of 7 steps, an update every 20 steps
  c.total_steps = 1000000;
  OnlineTrainer trainer(
      PpoAgent(c, kObs, kAct, Vector::Constant(kAct, -1.0), Vector::Constant(kAct, 1.0)),
      /*num_reward_terms=*/2);
  std::vector<Stream> streams{Stream(3), Stream(7), Stream(2)};
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(trainer.add_block(streams[static_cast<std::size_t>(k)].n), k);
    EnvStepView reset = streams[static_cast<std::size_t>(k)].view();
    reset.is_reset = true;
    ASSERT_NE(trainer.step(k, reset).actions, nullptr);
  }
  const int order[] = {0, 1, 0, 2, 0, 0, 1};  // unequal speeds
  const auto step = [&](int t, bool count) -> long {
    const int k = order[t % 7];
    Stream& s = streams[static_cast<std::size_t>(k)];
    s.next();
    if (count && trainer.next_step_updates(k)) count = false;  // may update: not counted
    AllocationCounter counter;
    trainer.step(k, s.view());
    const long allocations = counter.stop();
    return count ? allocations : -1;
  };
  for (int t = 0; t < 2000; ++t) step(t, false);  // warm-up
  const long updates_before = trainer.agent().updates();
  long counted = 0, allocations = 0;
  for (int t = 0; t < 700; ++t) {
    const long a = step(t, true);
    if (a < 0) continue;
    allocations += a;
    ++counted;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(counted, 400);
  EXPECT_EQ(trainer.agent().updates(), updates_before + 35);  // 700 steps x 4 samples / 80
}

TEST(HotPathAllocations, EnvPoolStepAllocatesNothingAlsoWhenEpisodesReset) {
  ppos::envs::TaskOptions options;
  options.max_episode_steps = 7;  // automatic resets among the counted steps
  ppos::envs::EnvPool pool("Hopper", kEnvs, 2, 3, "", options);
  std::vector<double> obs(static_cast<std::size_t>(kEnvs * pool.obs_dim()));
  std::vector<double> actions(static_cast<std::size_t>(kEnvs * pool.act_dim()), 0.1);
  ppos::envs::StepBatch batch;
  pool.reset(obs.data());
  for (int k = 0; k < 10; ++k) pool.step(actions.data(), batch);
  AllocationCounter counter;
  long resets = 0;
  for (int k = 0; k < kSteps; ++k) {
    pool.step(actions.data(), batch);
    for (int i = 0; i < kEnvs; ++i) resets += batch.truncated[static_cast<std::size_t>(i)];
  }
  EXPECT_EQ(counter.stop(), 0);
  EXPECT_GT(resets, 0);
}

/// Allocations of kSteps steps of `task` after a warm-up step, with a reset every 20 steps and
/// at the end.
long allocations_of_steps(ppos::envs::Task& task) {
  std::vector<double> obs(static_cast<std::size_t>(task.obs_dim()));
  const std::vector<double> action(static_cast<std::size_t>(task.act_dim()), 0.05);
  task.seed(1);
  task.reset(obs.data());
  task.step(action.data(), task.act_dim(), obs.data());
  AllocationCounter counter;
  for (int k = 1; k <= kSteps; ++k) {
    task.step(action.data(), task.act_dim(), obs.data());
    if (k % 20 == 0) task.reset(obs.data());
  }
  task.reset(obs.data());
  return counter.stop();
}

TEST(HotPathAllocations, TaskStepAllocatesNothing) {
  for (const std::string& name : ppos::envs::task_names()) {
    const std::unique_ptr<ppos::envs::Task> task = ppos::envs::make_task(name);
    EXPECT_EQ(allocations_of_steps(*task), 0) << name;
  }
}

TEST(HotPathAllocations, TaskFileStepAndResetAllocateNothing) {
  ppos::taskfile::install_task_file_loader();
  for (const char* file : {"HalfCheetah", "Reacher", "InvertedPendulum", "CartPoleSwingUp"}) {
    // CartPoleSwingUp's resets draw its randomisation into a model copy and run mj_setConst.
    const std::unique_ptr<ppos::envs::Task> task =
        ppos::envs::make_task(std::string(PPOS_TEST_TASK_DIR) + "/" + file + ".yaml");
    EXPECT_EQ(allocations_of_steps(*task), 0) << file;
    EXPECT_EQ(task->episode_parameters().empty(), std::string(file) != "CartPoleSwingUp");
  }
}

TEST(HotPathAllocations, TheCounterSeesEigenAndOperatorNew) {
  AllocationCounter counter;
  Vector v = Vector::Zero(1000);
  auto* p = new std::vector<int>(10);
  delete p;
  EXPECT_GE(counter.stop(), 3);
  EXPECT_EQ(v.size(), 1000);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
