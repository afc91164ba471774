// Environment steps per second of an evaluation against those of collection (prints a table;
// not a test). HalfCheetah, the default networks (config/base.yaml: 2 x 64 tanh), untrained
// (the speed does not depend on the weights: HalfCheetah's episodes always last 1,000 steps).
//
//   collection  an in-process EnvPool of 8 environments on `threads` threads with the learner's
//               sampling and storing (PpoAgent::act, EnvPool::step, PpoAgent::observe); updates
//               (a checkpoint's rollouts fill up) run between the timed steps.
//   evaluation  PolicyEvaluator::evaluate() of `episodes` deterministic test episodes at once on
//               a pool of `threads` threads (the trainer's evaluation; 10 episodes for the
//               default 250,000-step budget), every step's actions from one batched forward.
//   inference   the deterministic policy alone for `episodes` observations: one batch
//               (act_batch) against one call per observation (act), as the evaluation did before.
// Each figure is the best of 3 repetitions.
//
// MuJoCo's cost per step depends on the state (contacts, solver iterations), so the figures
// depend on the policy: an untrained one lets the cheetah lie on the ground (more contacts) while
// a trained one runs. With a checkpoint (e.g. the main job's runs/main_job/*.ckpt), collection
// samples from its learner and the evaluation plays its mean actions, which is what a training
// run's collection and evaluations do near its end.
//
// Usage: ppos_bench_evaluation [threads=2] [episodes=10] [checkpoint]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "ppos/core/checkpoint.hpp"
#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/ppo_agent.hpp"
#include "ppos/envs/env_pool.hpp"
#include "ppos/evaluation/policy_evaluator.hpp"

using namespace ppos;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

core::PpoConfig default_config() {
  core::PpoConfig c;
  c.num_envs = 8;
  c.rollout_steps = 4000;  // no update inside the measured 2,000 steps
  c.minibatch_size = 64;
  c.repeat = 10;
  c.actor_hidden = {64, 64};
  c.critic_hidden = {64, 64};
  c.activation = core::Activation::kTanh;
  c.total_steps = 100000000;
  return c;
}

// The checkpoint's learner, if one was given (its rollouts made long, as default_config()'s).
std::string g_checkpoint;

core::PpoAgent make_agent(const envs::EnvPool& pool) {
  if (!g_checkpoint.empty()) {
    core::LoadedCheckpoint loaded = core::load_checkpoint(g_checkpoint);
    if (loaded.agent.obs_dim() != pool.obs_dim() || loaded.agent.act_dim() != pool.act_dim()) {
      throw std::invalid_argument(g_checkpoint + ": not a HalfCheetah checkpoint");
    }
    return std::move(loaded.agent);
  }
  const auto& t = pool.task(0);
  return core::PpoAgent(default_config(), pool.obs_dim(), pool.act_dim(),
                        core::ConstVectorMap(t.action_low().data(), pool.act_dim()),
                        core::ConstVectorMap(t.action_high().data(), pool.act_dim()));
}

// Collection: env steps/s of `batches` steps of 8 environments.
double collection_rate(int threads, int batches) {
  envs::EnvPool pool("HalfCheetah", 8, threads, 0);
  core::PpoAgent agent = make_agent(pool);
  const int n = pool.num_envs(), d = pool.obs_dim();
  std::vector<double> obs(static_cast<std::size_t>(n * d));
  pool.reset(obs.data());
  agent.reset(0, core::ConstMatrixMap(obs.data(), d, n));
  envs::StepBatch batch;
  core::Vector rewards(n), terminated(n), truncated(n);
  double seconds = 0.0;  // of acting, stepping and storing; a checkpoint's updates are not timed
  for (int k = 0; k < batches; ++k) {
    if (agent.ready_to_update()) agent.update();
    const auto start = Clock::now();
    const core::Matrix& actions = agent.act(0);
    pool.step(actions.data(), batch);
    for (int i = 0; i < n; ++i) {
      rewards(i) = batch.reward[static_cast<std::size_t>(i)];
      terminated(i) = batch.terminated[static_cast<std::size_t>(i)];
      truncated(i) = batch.truncated[static_cast<std::size_t>(i)];
    }
    agent.observe(0, rewards, terminated, truncated, core::ConstMatrixMap(batch.obs.data(), d, n),
                  core::ConstMatrixMap(batch.final_obs.data(), d, n));
    seconds += seconds_since(start);
  }
  return static_cast<double>(n) * batches / seconds;
}

// Evaluation: env steps/s of one evaluate() (every episode's steps counted).
double evaluation_rate(int threads, int episodes) {
  evaluation::PolicyEvaluator evaluator("HalfCheetah", episodes, threads, 12345);
  envs::EnvPool shapes("HalfCheetah", 1, 1, 0);
  core::DeterministicPolicy policy(make_agent(shapes));
  const auto start = Clock::now();
  const evaluation::EvaluationResult r = evaluator.evaluate(policy);
  const double seconds = seconds_since(start);
  double steps = 0.0;
  for (int length : r.lengths) steps += length;
  return steps / seconds;
}

// The policy alone: observations/s, batched or one call each.
double inference_rate(int episodes, bool batched) {
  envs::EnvPool shapes("HalfCheetah", 1, 1, 0);
  core::DeterministicPolicy policy(make_agent(shapes));
  const int d = policy.obs_dim(), a = policy.act_dim();
  std::vector<double> obs(static_cast<std::size_t>(episodes * d)),
      actions(static_cast<std::size_t>(episodes * a));
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = 0.01 * static_cast<double>(i % 37);
  const int rounds = 20000;
  const auto start = Clock::now();
  for (int k = 0; k < rounds; ++k) {
    if (batched) {
      policy.act_batch(obs.data(), episodes, actions.data());
    } else {
      for (int i = 0; i < episodes; ++i) policy.act(obs.data() + i * d, d, actions.data() + i * a);
    }
  }
  return static_cast<double>(rounds) * episodes / seconds_since(start);
}

template <typename F>
double best_of_3(F f) {
  double best = 0.0;
  for (int r = 0; r < 3; ++r) best = std::max(best, f());
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const int threads = argc > 1 ? std::atoi(argv[1]) : 2;
  const int episodes = argc > 2 ? std::atoi(argv[2]) : 10;
  if (argc > 3) g_checkpoint = argv[3];
  if (threads < 1 || episodes < 1) {
    std::fprintf(stderr,
                 "usage: ppos_bench_evaluation [threads >= 1] [episodes >= 1] [checkpoint]\n");
    return 1;
  }
  const double collect = best_of_3([&] { return collection_rate(threads, 2000); });
  const double evaluate = best_of_3([&] { return evaluation_rate(threads, episodes); });
  const double batched = best_of_3([&] { return inference_rate(episodes, true); });
  const double one_by_one = best_of_3([&] { return inference_rate(episodes, false); });
  std::printf("HalfCheetah, %s, %d threads\n",
              g_checkpoint.empty() ? "default networks (2 x 64 tanh), untrained"
                                   : ("the learner of " + g_checkpoint).c_str(),
              threads);
  std::printf("  collection, 8 envs (act + step + observe)   %10.0f env steps/s\n", collect);
  std::printf(
      "  evaluation, %2d episodes at once             %10.0f env steps/s (%.2fx collection)\n",
      episodes, evaluate, evaluate / collect);
  std::printf("  policy for %2d observations, one batch       %10.0f observations/s\n", episodes,
              batched);
  std::printf(
      "  policy for %2d observations, one call each   %10.0f observations/s (batch: %.2fx)\n",
      episodes, one_by_one, batched / one_by_one);
  return 0;
}
