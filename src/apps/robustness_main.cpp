/// @file
/// `ppos_robustness`: a trained policy's test return across a sweep of one randomised parameter
/// of its task file, the others at their nominal values (ROS-free; PolicyEvaluator with
/// TaskOptions::fixed_parameters). One CSV row per value on stdout:
///     ppos_robustness --task CartPoleSwingUp --checkpoint run.ckpt
///         --parameter body_mass/pole --values 0.5,0.75,1,1.5,2 --episodes 20
/// The parameter is one the task file randomises (an EpisodeParameter name: "body_mass/pole");
/// its value is what the randomisation would draw (a scale or an offset).

#include <cstdio>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/cli/command_line.hpp"
#include "ppos/core/checkpoint.hpp"
#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/parse_number.hpp"
#include "ppos/evaluation/policy_evaluator.hpp"
#include "ppos/taskfile/task_file_loader.hpp"

namespace {

struct Arguments {
  std::string task, checkpoint, parameter;
  std::vector<double> values;
  int episodes = 10, threads = 2;
  std::uint64_t seed = 0;
};

double number(const std::string& flag, const std::string& text) {
  const std::optional<double> value = ppos::core::parse_double(text);
  if (!value) throw ppos::cli::UsageError(flag + ": '" + text + "' is not a number");
  return *value;
}

/// The command line, or nothing when it asked for --help (printed).
std::optional<Arguments> parse(int argc, char** argv) {
  CLI::App app;
  app.description(
      "One CSV row per value: parameter,value,mean_return,std_return,mean_length,returns\n"
      "(the test episodes of the checkpoint's deterministic policy, the task's other randomised\n"
      "parameters at their nominal values, initial states seeded from S as in training's tests).");
  std::string task, checkpoint, parameter, values, episodes, threads, seed;
  const auto add = [&](const char* flag, std::string& target, const char* value, const char* doc) {
    return app.add_option(flag, target, doc)
        ->type_name(value)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  };
  add("--task", task, "TASK", "the task file (or its name) the checkpoint was trained on");
  add("--checkpoint", checkpoint, "FILE", "the trained policy");
  add("--parameter", parameter, "NAME",
      "a parameter the task file randomises (an episode parameter: body_mass/pole)");
  add("--values", values, "V1,V2,...",
      "the parameter's values, as the randomisation would draw them (a scale or an offset)");
  CLI::Option* episodes_flag = add("--episodes", episodes, "N", "test episodes per value (10)");
  CLI::Option* threads_flag = add("--threads", threads, "T", "threads stepping them (2)");
  CLI::Option* seed_flag = add("--seed", seed, "S", "the seed of their initial states (0)");
  ppos::cli::set_up_help(app,
                         "ppos_robustness --task TASK --checkpoint FILE --parameter NAME "
                         "--values V1,V2,... [options]",
                         24, 100);
  const std::string help = ppos::cli::parse(app, argc, argv);
  if (!help.empty()) {
    std::fputs(help.c_str(), stdout);
    return std::nullopt;
  }
  Arguments a;
  a.task = task;
  a.checkpoint = checkpoint;
  a.parameter = parameter;
  std::stringstream list(values);
  for (std::string item; std::getline(list, item, ',');)
    a.values.push_back(number("--values", item));
  if (episodes_flag->count() > 0) a.episodes = static_cast<int>(number("--episodes", episodes));
  if (threads_flag->count() > 0) a.threads = static_cast<int>(number("--threads", threads));
  if (seed_flag->count() > 0) a.seed = static_cast<std::uint64_t>(number("--seed", seed));
  if (a.task.empty() || a.checkpoint.empty() || a.parameter.empty() || a.values.empty()) {
    throw ppos::cli::UsageError(
        "--task, --checkpoint, --parameter and --values are required (ppos_robustness --help: "
        "the usage)");
  }
  if (a.episodes < 1 || a.threads < 1) {
    throw ppos::cli::UsageError("--episodes, --threads >= 1");
  }
  return a;
}

int run(const Arguments& a) {
  const ppos::core::LoadedCheckpoint loaded = ppos::core::load_checkpoint(a.checkpoint);
  ppos::core::DeterministicPolicy policy(loaded.agent);
  std::printf("parameter,value,mean_return,std_return,mean_length,returns\n");
  for (double value : a.values) {
    ppos::envs::TaskOptions options;
    options.randomise = false;  // every other randomised parameter at its nominal value
    options.fixed_parameters[a.parameter] = value;
    // The test environments' seed of the training run (TrainingRun: seed + 1000003).
    ppos::evaluation::PolicyEvaluator evaluator(a.task, a.episodes, a.threads, a.seed + 1000003ULL,
                                                "", options);
    const ppos::evaluation::EvaluationResult r = evaluator.evaluate(policy);
    std::string returns;
    for (double x : r.returns) {
      char text[32];
      std::snprintf(text, sizeof(text), "%.6g", x);
      returns += (returns.empty() ? "" : ";") + std::string(text);
    }
    std::printf("%s,%.6g,%.6g,%.6g,%.6g,%s\n", a.parameter.c_str(), value, r.mean_return,
                r.std_return, r.mean_length, returns.c_str());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    ppos::taskfile::install_task_file_loader();
    const std::optional<Arguments> arguments = parse(argc, argv);
    return arguments ? run(*arguments) : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ppos_robustness: %s\n", e.what());
    return 1;
  }
}
