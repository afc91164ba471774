// Speed of the learning core on the workloads measured for the PyTorch 1.13 CPU stack that
// Tianshou uses:
//   W-upd          PPOS update of the paper's networks (actor and critic: one hidden layer of 128
//                  ReLU units, state-independent log std) on HalfCheetah-sized data (obs 17,
//                  act 6): 2048 samples, minibatch 128, 10 epochs = 160 Adam steps.
//   W-upd-default  the same update of the default networks (config/base.yaml: actor and critic
//                  2 x 64 tanh, minibatch 64, 10 epochs = 320 Adam steps).
//                  Both: sample-gradients/s, on 1 and 2 update threads (set_update_threads()).
//   W-act          deterministic action for one observation. Figure: actions/s.
//   W-step         one collection step of the learner for 8 HalfCheetah-sized environments
//                  (PpoAgent::act, then observe), the per-step work of training. Env steps/s.
//
//   ppos_bench_core [--torch_reference=DIR] [Google Benchmark flags]
//
// With --torch_reference (or PPOS_TORCH_REFERENCE in the environment) naming the directory of
// the PyTorch reference scripts (w_upd_paper_and_w_act.py, w_upd_default.py), they run first,
// pinned to CPU 0 (taskset -c 0, /usr/bin/python3), and a table of both figures and their
// ratios ends the output. Without it, or when they fail, the table says so.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <vector>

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

// config/base.yaml's networks and optimisation (the PpoConfig defaults elsewhere).
PpoConfig default_workload_config() {
  PpoConfig c = workload_config();
  c.minibatch_size = 64;
  c.actor_hidden = {64, 64};
  c.critic_hidden = {64, 64};
  c.activation = Activation::kTanh;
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
  agent.reset(0, obs);
  for (int t = 0; t < kSteps; ++t) {
    agent.act(0);
    fill(obs);
    final_obs = obs;
    for (int i = 0; i < kEnvs; ++i) rewards(i) = rng.normal();
    truncated.setConstant(t == kSteps - 1 ? 1.0 : 0.0);
    agent.observe(0, rewards, terminated, truncated, obs, final_obs);
  }
}

void time_update(benchmark::State& state, const PpoConfig& config) {
  PpoAgent agent(config, kObsDim, kActDim, Vector::Constant(kActDim, -1.0),
                 Vector::Constant(kActDim, 1.0));
  agent.set_update_threads(static_cast<int>(state.range(0)));
  Rng rng(2);
  long gradients = 0;
  for (auto _ : state) {
    state.PauseTiming();
    collect(agent, rng);
    state.ResumeTiming();
    const UpdateStats stats = agent.update();
    benchmark::DoNotOptimize(stats.policy_loss);
    gradients += static_cast<long>(stats.minibatches) * config.minibatch_size;
  }
  state.counters["sample_gradients_per_s"] =
      benchmark::Counter(static_cast<double>(gradients), benchmark::Counter::kIsRate);
}

void BM_W_upd_PposUpdate(benchmark::State& state) {
  time_update(state, workload_config());
}
BENCHMARK(BM_W_upd_PposUpdate)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_W_upd_default(benchmark::State& state) {
  time_update(state, default_workload_config());
}
BENCHMARK(BM_W_upd_default)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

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
  agent.reset(0, obs);
  for (auto _ : state) {
    if (agent.ready_to_update()) {
      state.PauseTiming();
      agent.update();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(agent.act(0).data());
    agent.observe(0, rewards, terminated, truncated, obs, final_obs);
  }
  state.counters["env_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kEnvs, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_W_step_ActAndObserve)->UseRealTime();

// --- The PyTorch reference and the summary table ---------------------------------------------

struct TorchFigures {
  std::optional<double> upd_paper, act, upd_default;
  std::string problem;  ///< why a figure is missing
};

std::string run_command(const std::string& command, bool& ok) {
  std::string output;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) {
    ok = false;
    return "";
  }
  char buffer[512];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  ok = ::pclose(pipe) == 0;
  return output;
}

std::optional<double> figure(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (std::regex_search(text, m, std::regex(pattern))) return std::stod(m[1].str());
  return std::nullopt;
}

TorchFigures run_torch(const std::string& dir) {
  TorchFigures t;
  const std::string pin =
      std::system("taskset -c 0 true >/dev/null 2>&1") == 0 ? "taskset -c 0 " : "";
  for (const std::string script : {"w_upd_paper_and_w_act.py 1", "w_upd_default.py"}) {
    const std::string command = pin + "/usr/bin/python3 " + dir + "/" + script;
    std::printf("PyTorch reference: %s\n", command.c_str());
    std::fflush(stdout);
    bool ok = false;
    const std::string out = run_command(command, ok);
    std::printf("%s", out.c_str());
    if (!ok) t.problem += "'" + command + "' failed; ";
    if (!t.upd_paper) t.upd_paper = figure(out, R"(W-upd torch threads=1: ([0-9.]+))");
    if (!t.act) t.act = figure(out, R"(W-act torch threads=1: ([0-9.]+))");
    if (!t.upd_default) t.upd_default = figure(out, R"(torch 2x64 tanh mb64: ([0-9.]+))");
  }
  return t;
}

// The console output as usual, and each benchmark's first counter kept for the table.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.counters.empty()) continue;
      figures[run.benchmark_name()] = run.counters.begin()->second.value;
    }
  }
  std::map<std::string, double> figures;
};

void print_table(const std::map<std::string, double>& ppos, const TorchFigures& torch,
                 const std::string& torch_note) {
  struct Row {
    const char* workload;
    const char* benchmark;
    const char* unit;
    std::optional<double> reference;
  };
  const std::vector<Row> rows{
      {"W-upd, 1 thread", "BM_W_upd_PposUpdate/threads:1/real_time", "sample-gradients/s",
       torch.upd_paper},
      {"W-upd, 2 threads", "BM_W_upd_PposUpdate/threads:2/real_time", "sample-gradients/s",
       torch.upd_paper},
      {"W-upd-default, 1 thread", "BM_W_upd_default/threads:1/real_time", "sample-gradients/s",
       torch.upd_default},
      {"W-upd-default, 2 threads", "BM_W_upd_default/threads:2/real_time", "sample-gradients/s",
       torch.upd_default},
      {"W-act", "BM_W_act_DeterministicAction/real_time", "actions/s", torch.act},
      {"W-step", "BM_W_step_ActAndObserve/real_time", "env steps/s", std::nullopt},
  };
  std::printf("\n%-26s %14s %16s %8s  %s\n", "workload", "ppos", "PyTorch 1 thread", "ratio",
              "unit");
  for (const Row& row : rows) {
    const auto it = ppos.find(row.benchmark);
    if (it == ppos.end()) continue;  // filtered out
    if (row.reference) {
      std::printf("%-26s %14.0f %16.0f %7.1fx  %s\n", row.workload, it->second, *row.reference,
                  it->second / *row.reference, row.unit);
    } else {
      std::printf("%-26s %14.0f %16s %8s  %s\n", row.workload, it->second, "-", "-", row.unit);
    }
  }
  if (!torch_note.empty()) std::printf("PyTorch: %s\n", torch_note.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::string torch_dir;
  if (const char* env = std::getenv("PPOS_TORCH_REFERENCE")) torch_dir = env;
  std::vector<char*> args;
  const std::string flag = "--torch_reference=";
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind(flag, 0) == 0) {
      torch_dir = arg.substr(flag.size());
    } else {
      args.push_back(argv[i]);
    }
  }
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;

  TorchFigures torch;
  std::string note;
  if (torch_dir.empty()) {
    note =
        "not run (give --torch_reference=DIR or PPOS_TORCH_REFERENCE=DIR, the directory of "
        "w_upd_paper_and_w_act.py and w_upd_default.py)";
  } else {
    torch = run_torch(torch_dir);
    if (!torch.upd_paper || !torch.act || !torch.upd_default) {
      note = "missing figures (" + torch.problem + "see the output above)";
    } else {
      note = "measured in this run, pinned to CPU 0; ratios = ppos / PyTorch";
    }
  }
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_table(reporter.figures, torch, note);
  benchmark::Shutdown();
  return 0;
}
