// EnvPool tests: thread-count independence with auto-resets, final observations, seeding, and
// bad actions rejected before any environment is stepped.

#include <gtest/gtest.h>
#include <sched.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ppos/envs/env_pool.hpp"
#include "ppos/envs/random.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/envs/thread_affinity.hpp"

namespace ppos::envs {
namespace {

std::vector<double> random_actions(const EnvPool& pool, std::mt19937_64& gen) {
  const Task& t = pool.task(0);
  std::vector<double> a(static_cast<std::size_t>(pool.num_envs() * pool.act_dim()));
  for (std::size_t k = 0; k < a.size(); ++k) {
    const std::size_t j = k % static_cast<std::size_t>(pool.act_dim());
    const double u = static_cast<double>(gen() >> 11) * 0x1.0p-53;
    // Slightly beyond the range, so the clipping path runs too.
    a[k] = t.action_low()[j] + (t.action_high()[j] - t.action_low()[j]) * (1.2 * u - 0.1);
  }
  return a;
}

template <typename T>
bool bit_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// The whole record of a 200-step run, auto-resets included.
struct Record {
  std::vector<double> obs, final_obs, reward, terms;
  std::vector<std::uint8_t> terminated, truncated;
  int dones = 0;
};

Record run_pool(const std::string& task, int num_envs, int num_threads, const TaskOptions& options,
                int steps = 200, const std::vector<int>& worker_cpus = {}) {
  EnvPool pool(task, num_envs, num_threads, 2024, "", options);
  if (!worker_cpus.empty()) pool.pin_workers(worker_cpus);
  EXPECT_EQ(pool.num_threads(), std::min(num_threads, num_envs));
  Record rec;
  std::vector<double> obs(static_cast<std::size_t>(num_envs * pool.obs_dim()));
  pool.reset(obs.data());
  rec.obs = obs;
  std::mt19937_64 gen(77);
  StepBatch batch;
  for (int s = 0; s < steps; ++s) {
    const std::vector<double> a = random_actions(pool, gen);
    pool.step(a.data(), batch);
    auto append = [](auto& dst, const auto& src) { dst.insert(dst.end(), src.begin(), src.end()); };
    append(rec.obs, batch.obs);
    append(rec.final_obs, batch.final_obs);
    append(rec.reward, batch.reward);
    append(rec.terms, batch.reward_terms);
    append(rec.terminated, batch.terminated);
    append(rec.truncated, batch.truncated);
    for (int i = 0; i < num_envs; ++i) rec.dones += batch.terminated[i] || batch.truncated[i];
  }
  return rec;
}

void expect_same(const Record& a, const Record& b) {
  EXPECT_TRUE(bit_equal(a.obs, b.obs));
  EXPECT_TRUE(bit_equal(a.final_obs, b.final_obs));
  EXPECT_TRUE(bit_equal(a.reward, b.reward));
  EXPECT_TRUE(bit_equal(a.terms, b.terms));
  EXPECT_TRUE(bit_equal(a.terminated, b.terminated));
  EXPECT_TRUE(bit_equal(a.truncated, b.truncated));
  EXPECT_EQ(a.dones, b.dones);
}

TEST(EnvPool, OneAndTwoThreadsGiveBitIdenticalResultsWithTerminations) {
  const Record one = run_pool("Hopper", 5, 1, {});
  const Record two = run_pool("Hopper", 5, 2, {});
  EXPECT_GT(one.dones, 0) << "random actions should topple the hopper within 200 steps";
  expect_same(one, two);
}

TEST(EnvPool, OneAndTwoThreadsGiveBitIdenticalResultsWithTruncations) {
  TaskOptions options;
  options.max_episode_steps = 30;
  const Record one = run_pool("HalfCheetah", 4, 1, options);
  const Record two = run_pool("HalfCheetah", 4, 2, options);
  const Record many = run_pool("HalfCheetah", 4, 8, options);  // clamped to 4 threads
  EXPECT_EQ(one.dones, 4 * (200 / 30));
  expect_same(one, two);
  expect_same(one, many);
}

int first_allowed_cpu() {
  cpu_set_t set;
  CPU_ZERO(&set);
  EXPECT_EQ(sched_getaffinity(0, sizeof(set), &set), 0);
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) return c;
  }
  return -1;
}

TEST(EnvPool, PinnedWorkersGiveTheSameResults) {
  // Both workers on one CPU: the list is cycled.
  TaskOptions options;
  options.max_episode_steps = 30;
  const Record free = run_pool("HalfCheetah", 4, 3, options);
  const Record pinned = run_pool("HalfCheetah", 4, 3, options, 200, {first_allowed_cpu()});
  expect_same(free, pinned);
}

TEST(EnvPool, PinWorkersRefusesAnEmptyListOrAnUnavailableCpu) {
  EnvPool pool("HalfCheetah", 2, 2, 0);
  EXPECT_THROW(pool.pin_workers({}), std::invalid_argument);
  try {
    pool.pin_workers({CPU_SETSIZE + 5});
    FAIL() << "an unavailable CPU was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("worker 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(CPU_SETSIZE + 5)), std::string::npos)
        << e.what();
  }
}

TEST(ThreadAffinity, PinsTheCallingThread) {
  const int cpu = first_allowed_cpu();
  std::thread t([cpu] {
    pin_current_thread(cpu);
    cpu_set_t set;
    CPU_ZERO(&set);
    ASSERT_EQ(sched_getaffinity(0, sizeof(set), &set), 0);
    EXPECT_EQ(CPU_COUNT(&set), 1);
    EXPECT_TRUE(CPU_ISSET(cpu, &set));
    EXPECT_EQ(sched_getcpu(), cpu);
  });
  t.join();
  EXPECT_THROW(pin_current_thread(-1), std::invalid_argument);
  EXPECT_THROW(pin_current_thread(CPU_SETSIZE + 5), std::invalid_argument);
}

TEST(EnvPool, FinalObservationOnAutoReset) {
  TaskOptions options;
  options.max_episode_steps = 7;
  EnvPool pool("Reacher", 3, 2, 5, "", options);
  const int od = pool.obs_dim();
  std::vector<double> obs(static_cast<std::size_t>(3 * od));
  pool.reset(obs.data());
  std::mt19937_64 gen(3);
  StepBatch batch;
  int done_seen = 0;
  for (int s = 1; s <= 15; ++s) {
    const std::vector<double> a = random_actions(pool, gen);
    pool.step(a.data(), batch);
    ASSERT_EQ(batch.obs.size(), static_cast<std::size_t>(3 * od));
    ASSERT_EQ(batch.reward_terms.size(), static_cast<std::size_t>(3 * pool.num_reward_terms()));
    for (int i = 0; i < 3; ++i) {
      const std::vector<double> row(batch.obs.begin() + i * od, batch.obs.begin() + (i + 1) * od);
      const std::vector<double> final_row(batch.final_obs.begin() + i * od,
                                          batch.final_obs.begin() + (i + 1) * od);
      std::vector<double> now(static_cast<std::size_t>(od));
      pool.task(i).observation(now.data());
      EXPECT_EQ(row, now);  // obs is the env's current observation
      const bool done = batch.terminated[i] || batch.truncated[i];
      EXPECT_EQ(done, s % 7 == 0);
      EXPECT_EQ(batch.reward[i], batch.reward_terms[i * 2] + batch.reward_terms[i * 2 + 1]);
      if (done) {
        ++done_seen;
        EXPECT_EQ(pool.task(i).elapsed_steps(), 0);  // already reset
        EXPECT_NE(final_row, row);
      } else {
        EXPECT_EQ(final_row, row);
        EXPECT_EQ(pool.task(i).elapsed_steps(), s % 7);
      }
    }
  }
  EXPECT_EQ(done_seen, 6);
}

TEST(EnvPool, EnvironmentsAreSeededFromPoolSeedAndIndex) {
  EnvPool pool("Walker2d", 3, 2, 99);
  const int od = pool.obs_dim();
  std::vector<double> obs(static_cast<std::size_t>(3 * od)), again(obs.size());
  pool.reset(obs.data());
  pool.reset(again.data());
  EXPECT_EQ(obs, again);  // reset() re-seeds
  for (int i = 0; i < 3; ++i) {
    auto solo = make_task("Walker2d");
    solo->seed(env_seed(99, i));
    std::vector<double> solo_obs(static_cast<std::size_t>(od));
    solo->reset(solo_obs.data());
    EXPECT_EQ(solo_obs, std::vector<double>(obs.begin() + i * od, obs.begin() + (i + 1) * od));
  }
  EXPECT_NE(std::vector<double>(obs.begin(), obs.begin() + od),
            std::vector<double>(obs.begin() + od, obs.begin() + 2 * od));
  EXPECT_NE(env_seed(99, 0), env_seed(99, 1));
  EXPECT_NE(env_seed(99, 0), env_seed(100, 0));
}

TEST(EnvPool, BadActionPropagatesWithEnvIndexAndNoEnvIsStepped) {
  EnvPool pool("Ant", 4, 2, 1);
  std::vector<double> obs(static_cast<std::size_t>(4 * pool.obs_dim()));
  pool.reset(obs.data());
  std::mt19937_64 gen(1);
  StepBatch batch;
  std::vector<double> a = random_actions(pool, gen);
  pool.step(a.data(), batch);

  auto snapshot = [&] {
    std::vector<double> s;
    for (int i = 0; i < 4; ++i) {
      const mjData* d = pool.task(i).data();
      s.insert(s.end(), d->qpos, d->qpos + pool.task(i).model()->nq);
      s.push_back(d->time);
      s.push_back(pool.task(i).elapsed_steps());
    }
    return s;
  };
  const std::vector<double> before = snapshot();
  a = random_actions(pool, gen);
  a[3 * pool.act_dim() + 2] = std::numeric_limits<double>::quiet_NaN();  // env 3, last slice
  try {
    pool.step(a.data(), batch);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "EnvPool: env 3: Ant: action[2] is NaN");
  }
  EXPECT_EQ(snapshot(), before);
  a[3 * pool.act_dim() + 2] = 0.0;
  EXPECT_NO_THROW(pool.step(a.data(), batch));  // the pool is still usable
}

TEST(EnvPool, RejectsBadConstructorArguments) {
  EXPECT_THROW(EnvPool("Hopper", 0, 1, 0), std::invalid_argument);
  EXPECT_THROW(EnvPool("Hopper", 2, 0, 0), std::invalid_argument);
  EXPECT_THROW(EnvPool("Hoppr", 2, 1, 0), std::invalid_argument);
  EXPECT_THROW(EnvPool("Hopper", 2, 1, 0, "/nonexistent"), std::runtime_error);
}

}  // namespace
}  // namespace ppos::envs
