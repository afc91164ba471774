// Throughput of the task suite against raw MuJoCo (prints a table; not a test).
//
// For each task, one environment on one thread is stepped with random in-range actions and
// automatic resets. The physical limit is measured on the very same trajectory: the raw loop
// replays the env's reset states and (clipped) actions with bare mj_step calls (frame_skip per env
// step) and mj_forward at the resets, so both loops run identical physics and their difference is
// the task logic alone (validation, clipping, reward, observation, reset noise,
// mj_rnePostConstraint for Ant/Humanoid). Each figure is the best of 5 (pool: 3) repetitions.
//
// Usage: ppos_bench_envs [seconds_per_measurement=0.3]

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "ppos/envs/env_pool.hpp"
#include "ppos/envs/task_registry.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using ppos::envs::Task;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A fixed table of in-range actions [count x act_dim], reused cyclically so that random-number
// generation stays out of the timed loops.
std::vector<double> action_table(const Task& task, int count, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  const int n = task.act_dim();
  std::vector<double> a(static_cast<std::size_t>(count * n));
  for (int k = 0; k < count; ++k) {
    for (int j = 0; j < n; ++j) {
      const double u = static_cast<double>(gen() >> 11) * 0x1.0p-53;
      a[k * n + j] = task.action_low()[j] + (task.action_high()[j] - task.action_low()[j]) * u;
    }
  }
  return a;
}

constexpr int kActions = 4096;

// What the raw replay needs from an env run: where episodes ended and the states they restarted in.
struct Episodes {
  std::vector<std::uint8_t> done;           // [steps]
  std::vector<std::vector<double>> starts;  // qpos ++ qvel after each reset, in order
};

double time_env(Task& task, const std::vector<double>& actions, int steps, Episodes* record) {
  const int n = task.act_dim();
  std::vector<double> obs(static_cast<std::size_t>(task.obs_dim()));
  const mjModel* m = task.model();
  auto save_start = [&] {
    if (record == nullptr) return;
    const mjData* d = task.data();
    std::vector<double> s(d->qpos, d->qpos + m->nq);
    s.insert(s.end(), d->qvel, d->qvel + m->nv);
    record->starts.push_back(std::move(s));
  };
  task.seed(1);
  task.reset(obs.data());
  save_start();
  const auto t0 = Clock::now();
  for (int k = 0; k < steps; ++k) {
    const ppos::envs::StepOutcome r = task.step(actions.data() + (k % kActions) * n, n, obs.data());
    const bool done = r.terminated || r.truncated;
    if (record != nullptr) record->done.push_back(done ? 1 : 0);
    if (done) {
      task.reset(obs.data());
      save_start();
    }
  }
  return seconds_since(t0);
}

// Replays the recorded trajectory with bare MuJoCo calls; `identical` tells whether it ended in
// the env's final state bit for bit (i.e. both loops really ran the same physics).
double time_raw(const Task& task, const std::vector<double>& actions, int steps,
                const Episodes& episodes, bool* identical) {
  const mjModel* m = task.model();
  mjData* d = mj_makeData(m);
  const int n = task.act_dim(), fs = task.frame_skip();
  std::size_t next_start = 0;
  auto restart = [&] {
    mj_resetData(m, d);
    const std::vector<double>& s = episodes.starts[next_start++];
    mju_copy(d->qpos, s.data(), m->nq);
    mju_copy(d->qvel, s.data() + m->nq, m->nv);
    mj_forward(m, d);
  };
  restart();
  const auto t0 = Clock::now();
  for (int k = 0; k < steps; ++k) {
    mju_copy(d->ctrl, actions.data() + (k % kActions) * n, n);  // already in range
    for (int s = 0; s < fs; ++s) mj_step(m, d);
    if (episodes.done[static_cast<std::size_t>(k)]) restart();
  }
  const double t = seconds_since(t0);
  *identical = std::equal(d->qpos, d->qpos + m->nq, task.data()->qpos) &&
               std::equal(d->qvel, d->qvel + m->nv, task.data()->qvel);
  mj_deleteData(d);
  return t;
}

double time_pool(const std::string& name, int num_envs, int num_threads, double budget) {
  ppos::envs::EnvPool pool(name, num_envs, num_threads, 7);
  const std::vector<double> table = action_table(pool.task(0), kActions, 3);
  const int n = pool.act_dim();
  std::vector<double> actions(static_cast<std::size_t>(num_envs * n));
  std::vector<double> obs(static_cast<std::size_t>(num_envs * pool.obs_dim()));
  ppos::envs::StepBatch batch;
  pool.reset(obs.data());
  auto run = [&](int steps) {
    const auto t0 = Clock::now();
    for (int k = 0; k < steps; ++k) {
      for (int i = 0; i < num_envs; ++i) {
        std::copy_n(table.data() + ((k * num_envs + i) % kActions) * n, n, actions.data() + i * n);
      }
      pool.step(actions.data(), batch);
    }
    return seconds_since(t0);
  };
  const double probe = run(50) / 50;
  const int steps = std::max(100, static_cast<int>(budget / probe));
  double best = 1e300;
  for (int rep = 0; rep < 3; ++rep) best = std::min(best, run(steps) / steps);
  return num_envs / best;
}

}  // namespace

int main(int argc, char** argv) {
  const double budget = argc > 1 ? std::atof(argv[1]) : 0.3;  // s per measurement
  std::printf("MuJoCo %s; best of 5 runs of ~%.2f s each; one env on one thread\n\n",
              mj_versionString(), budget);
  std::printf("%-17s %6s %8s %8s %12s %12s %10s %s\n", "task", "fskip", "steps", "resets",
              "env steps/s", "raw steps/s", "overhead", "same physics");
  for (const std::string& name : ppos::envs::task_names()) {
    auto task = ppos::envs::make_task(name);
    const std::vector<double> actions = action_table(*task, kActions, 11);
    const double probe = time_env(*task, actions, 200, nullptr) / 200;
    const int steps = std::max(500, static_cast<int>(budget / probe));
    Episodes episodes;
    time_env(*task, actions, steps, &episodes);  // records the trajectory the raw loop replays
    double best_env = 1e300, best_raw = 1e300;
    bool identical = true;
    for (int rep = 0; rep < 5; ++rep) {
      best_env = std::min(best_env, time_env(*task, actions, steps, nullptr));
      bool same = false;
      best_raw = std::min(best_raw, time_raw(*task, actions, steps, episodes, &same));
      identical = identical && same;
    }
    std::printf("%-17s %6d %8d %8zu %12.0f %12.0f %9.1f%% %s\n", name.c_str(), task->frame_skip(),
                steps, episodes.starts.size() - 1, steps / best_env, steps / best_raw,
                100.0 * (best_env - best_raw) / best_raw, identical ? "yes" : "NO");
  }

  std::printf("\nEnvPool, 8 envs (env steps/s summed over the envs)\n");
  std::printf("%-17s %14s %14s %8s\n", "task", "1 thread", "2 threads", "speedup");
  for (const std::string& name : ppos::envs::task_names()) {
    const double one = time_pool(name, 8, 1, budget);
    const double two = time_pool(name, 8, 2, budget);
    std::printf("%-17s %14.0f %14.0f %7.2fx\n", name.c_str(), one, two, two / one);
  }
  return 0;
}
