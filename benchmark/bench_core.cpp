// Speed of the learning core on the two workloads measured for the PyTorch 1.13 CPU stack that
// Tianshou uses (one thread each):
//   W-upd  PPOS update of the paper's networks (actor and critic: one hidden layer of 128 ReLU
//          units, state-independent log std) on HalfCheetah-sized data (obs 17, act 6):
//          2048 samples, minibatch 128, 10 epochs = 160 Adam steps. Figure: sample-gradients/s.
//   W-act  deterministic action for one observation. Figure: actions/s.
//   W-step one collection step of the learner for 8 HalfCheetah-sized environments
//          (PpoAgent::act, then observe), the per-step work of training. Figure: env steps/s.
// PyTorch reference on this machine: about 95,000 sample-gradients/s and 95,000 actions/s.
//
//   ppos_bench_core [--benchmark_repetitions=5 ...]   (Google Benchmark flags)

#include <benchmark/benchmark.h>

#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/ppo_agent.hpp"

using namespace ppos::core;

namespace {

constexpr int kObsDim = 17;
constexpr int kActDim = 6;
constexpr int kEnvs = 8;
constexpr int kSteps = 256;  // 8 x 256 = 2048 samples

PpoConfig workload_config() {
  PpoConfig c;
  c.method = ClipMethod::kPpos;
  c.alpha = "0.3";
  c.num_envs = kEnvs;
  c.rollout_steps = kSteps;
  c.minibatch_size = 128;
  c.repeat = 10;
  c.actor_hidden = {128};
  c.critic_hidden = {128};
  c.seed = 1;
  return c;
}

// Fills the agent's rollout with synthetic HalfCheetah-sized transitions.
void collect(PpoAgent& agent, Rng& rng) {
  Matrix obs(kObsDim, kEnvs), final_obs(kObsDim, kEnvs);
  Vector rewards(kEnvs), terminated = Vector::Zero(kEnvs), truncated = Vector::Zero(kEnvs);
  const auto fill = [&](Matrix& m) {
    for (int k = 0; k < m.size(); ++k) m(k) = rng.normal();
  };
  fill(obs);
  agent.reset(obs);
  for (int t = 0; t < kSteps; ++t) {
    agent.act();
    fill(obs);
    final_obs = obs;
    for (int i = 0; i < kEnvs; ++i) rewards(i) = rng.normal();
    truncated.setConstant(t == kSteps - 1 ? 1.0 : 0.0);
    agent.observe(rewards, terminated, truncated, obs, final_obs);
  }
}

void BM_W_upd_PposUpdate(benchmark::State& state) {
  PpoAgent agent(workload_config(), kObsDim, kActDim, Vector::Constant(kActDim, -1.0),
                 Vector::Constant(kActDim, 1.0));
  Rng rng(2);
  long gradients = 0;
  for (auto _ : state) {
    state.PauseTiming();
    collect(agent, rng);
    state.ResumeTiming();
    const UpdateStats stats = agent.update();
    benchmark::DoNotOptimize(stats.policy_loss);
    gradients += static_cast<long>(stats.minibatches) * 128;
  }
  state.counters["sample_gradients_per_s"] =
      benchmark::Counter(static_cast<double>(gradients), benchmark::Counter::kIsRate);
  state.counters["vs_pytorch_95k"] =
      benchmark::Counter(static_cast<double>(gradients) / 95000.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_W_upd_PposUpdate)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_W_act_DeterministicAction(benchmark::State& state) {
  PpoAgent agent(workload_config(), kObsDim, kActDim, Vector::Constant(kActDim, -1.0),
                 Vector::Constant(kActDim, 1.0));
  Rng rng(3);
  collect(agent, rng);  // non-trivial normaliser statistics
  agent.update();
  DeterministicPolicy policy(agent);
  std::vector<double> obs(kObsDim), action(kActDim);
  for (auto& x : obs) x = rng.normal();
  for (auto _ : state) {
    policy.act(obs.data(), kObsDim, action.data());
    benchmark::DoNotOptimize(action.data());
    benchmark::ClobberMemory();
  }
  state.counters["actions_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["vs_pytorch_95k"] = benchmark::Counter(
      static_cast<double>(state.iterations()) / 95000.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_W_act_DeterministicAction)->UseRealTime();

void BM_W_step_ActAndObserve(benchmark::State& state) {
  PpoConfig config = workload_config();
  config.rollout_steps = 2048;
  config.repeat = 1;  // the updates between rollouts are not timed: keep them short
  config.minibatch_size = 4096;
  PpoAgent agent(config, kObsDim, kActDim, Vector::Constant(kActDim, -1.0),
                 Vector::Constant(kActDim, 1.0));
  Rng rng(4);
  Matrix obs(kObsDim, kEnvs), final_obs(kObsDim, kEnvs);
  Vector rewards(kEnvs), terminated = Vector::Zero(kEnvs), truncated = Vector::Zero(kEnvs);
  for (int k = 0; k < obs.size(); ++k) obs(k) = rng.normal();
  final_obs = obs;
  for (int i = 0; i < kEnvs; ++i) rewards(i) = rng.normal();
  agent.reset(obs);
  for (auto _ : state) {
    if (agent.ready_to_update()) {
      state.PauseTiming();
      agent.update();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(agent.act().data());
    agent.observe(rewards, terminated, truncated, obs, final_obs);
  }
  state.counters["env_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kEnvs, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_W_step_ActAndObserve)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
