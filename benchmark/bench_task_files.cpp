/// @file
/// `ppos_bench_task_files`: the cost of a task file's step against the C++ task's.
///     ppos_bench_task_files [STEPS] [REPEATS]        the table (default 20000 steps, 15 repeats)
///     ppos_bench_task_files --only cpp|file TASK STEPS    one variant's step loop, for callgrind:
///       valgrind --tool=callgrind --collect-atstart=no --toggle-collect=ppos_bench_step_loop
///         ppos_bench_task_files --only file HalfCheetah 2000
/// For each task with a file of the same rules (tasks/HalfCheetah.yaml, Reacher.yaml,
/// InvertedPendulum.yaml) both tasks step the same pre-drawn random actions, resets included;
/// the two alternate in each repeat (so that the machine's drift hits both), and the ratio is
/// of the best time of each.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/envs/task_registry.hpp"
#include "ppos/taskfile/task_file_loader.hpp"

namespace {

using ppos::envs::Task;

std::string task_file(const std::string& name) {
  return std::string(PPOS_BENCH_TASK_DIR) + "/" + name + ".yaml";
}

std::vector<double> draw_actions(const Task& task, int steps) {
  std::mt19937_64 gen(1);
  std::vector<double> actions(static_cast<std::size_t>(steps * task.act_dim()));
  for (std::size_t k = 0; k < actions.size(); ++k) {
    const std::size_t j = k % static_cast<std::size_t>(task.act_dim());
    const double u = static_cast<double>(gen() >> 11) * 0x1.0p-53;
    actions[k] = task.action_low()[j] + (task.action_high()[j] - task.action_low()[j]) * u;
  }
  return actions;
}

}  // namespace

/// The measured loop: `steps` steps of `task`, reset when an episode ends. Its own symbol, so
/// that callgrind counts it alone (--toggle-collect=ppos_bench_step_loop).
extern "C" __attribute__((noinline)) double ppos_bench_step_loop(Task* task, const double* actions,
                                                                 int steps, double* obs) {
  double total = 0;
  const int act_dim = task->act_dim();
  for (int t = 0; t < steps; ++t) {
    const ppos::envs::StepOutcome r =
        task->step(actions + static_cast<std::size_t>(t) * act_dim, act_dim, obs);
    total += r.reward;
    if (r.terminated || r.truncated) task->reset(obs);
  }
  return total;
}

namespace {

double seconds_of(Task& task, const std::vector<double>& actions, int steps,
                  std::vector<double>& obs, double* total) {
  task.seed(3);
  task.reset(obs.data());
  const auto start = std::chrono::steady_clock::now();
  *total = ppos_bench_step_loop(&task, actions.data(), steps, obs.data());
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int table(int steps, int repeats) {
  std::printf("task              steps  C++ us/step  file us/step  file/C++ (best of %d)\n",
              repeats);
  for (const char* name : {"HalfCheetah", "Reacher", "InvertedPendulum"}) {
    const std::unique_ptr<Task> cpp = ppos::envs::make_task(name);
    const std::unique_ptr<Task> file = ppos::envs::make_task(task_file(name));
    const std::vector<double> actions = draw_actions(*cpp, steps);
    std::vector<double> obs(static_cast<std::size_t>(cpp->obs_dim()));
    double best_cpp = 1e30, best_file = 1e30, total_cpp = 0, total_file = 0;
    for (int r = 0; r < repeats; ++r) {
      // Alternate which goes first, so that neither always runs on a warmed or drifting core.
      if (r % 2 == 0) {
        best_cpp = std::min(best_cpp, seconds_of(*cpp, actions, steps, obs, &total_cpp));
        best_file = std::min(best_file, seconds_of(*file, actions, steps, obs, &total_file));
      } else {
        best_file = std::min(best_file, seconds_of(*file, actions, steps, obs, &total_file));
        best_cpp = std::min(best_cpp, seconds_of(*cpp, actions, steps, obs, &total_cpp));
      }
    }
    if (total_cpp != total_file) {
      std::fprintf(stderr, "%s: the two tasks' returns differ (%.17g, %.17g)\n", name, total_cpp,
                   total_file);
      return 1;
    }
    std::printf("%-16s %6d  %11.3f  %12.3f  %8.3f\n", name, steps, 1e6 * best_cpp / steps,
                1e6 * best_file / steps, best_file / best_cpp);
  }
  return 0;
}

int only(const std::string& variant, const std::string& name, int steps) {
  if (variant != "cpp" && variant != "file") throw std::invalid_argument("--only cpp or file");
  const std::unique_ptr<Task> task =
      ppos::envs::make_task(variant == "cpp" ? name : task_file(name));
  const std::vector<double> actions = draw_actions(*task, steps);
  std::vector<double> obs(static_cast<std::size_t>(task->obs_dim()));
  double total = 0;
  seconds_of(*task, actions, steps, obs, &total);
  std::printf("%s %s: %d steps, return %.17g\n", variant.c_str(), name.c_str(), steps, total);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    ppos::taskfile::install_task_file_loader();
    if (argc == 5 && std::string(argv[1]) == "--only") {
      return only(argv[2], argv[3], std::atoi(argv[4]));
    }
    const int steps = argc > 1 ? std::atoi(argv[1]) : 20000;
    const int repeats = argc > 2 ? std::atoi(argv[2]) : 15;
    if (steps < 1 || repeats < 1) throw std::invalid_argument("STEPS and REPEATS must be >= 1");
    return table(steps, repeats);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ppos_bench_task_files: %s\n", e.what());
    return 1;
  }
}
