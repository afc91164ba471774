/// @file
/// `ppos_robustness`: a trained policy's test return across a sweep of one randomised parameter
/// of its task file, the others at their nominal values (ROS-free; PolicyEvaluator with
/// TaskOptions::fixed_parameters). One CSV row per value on stdout:
///     ppos_robustness --task CartPoleSwingUp --checkpoint run.ckpt
///         --parameter body_mass/pole --values 0.5,0.75,1,1.5,2 --episodes 20
/// The parameter is one the task file randomises (an EpisodeParameter name: "body_mass/pole");
/// its value is what the randomisation would draw (a scale or an offset).

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/core/checkpoint.hpp"
#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/parse_number.hpp"
#include "ppos/evaluation/policy_evaluator.hpp"
#include "ppos/taskfile/task_file_loader.hpp"

namespace {

const char* kUsage =
    R"(Usage: ppos_robustness --task TASK --checkpoint FILE --parameter NAME --values V1,V2,...
                       [--episodes N (10)] [--seed S (0)] [--threads T (2)]
  One CSV row per value: parameter,value,mean_return,std_return,mean_length,returns
  (the test episodes of the checkpoint's deterministic policy, the task's other randomised
  parameters at their nominal values, initial states seeded from S as in training's tests).
)";

struct Arguments {
  std::string task, checkpoint, parameter;
  std::vector<double> values;
  int episodes = 10, threads = 2;
  std::uint64_t seed = 0;
};

double number(const std::string& flag, const std::string& text) {
  const std::optional<double> value = ppos::core::parse_double(text);
  if (!value) throw std::invalid_argument(flag + ": '" + text + "' is not a number");
  return *value;
}

Arguments parse(int argc, char** argv) {
  Arguments a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    }
    if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
    const std::string value = argv[++i];
    if (flag == "--task") {
      a.task = value;
    } else if (flag == "--checkpoint") {
      a.checkpoint = value;
    } else if (flag == "--parameter") {
      a.parameter = value;
    } else if (flag == "--values") {
      std::stringstream list(value);
      for (std::string item; std::getline(list, item, ',');) a.values.push_back(number(flag, item));
    } else if (flag == "--episodes") {
      a.episodes = static_cast<int>(number(flag, value));
    } else if (flag == "--threads") {
      a.threads = static_cast<int>(number(flag, value));
    } else if (flag == "--seed") {
      a.seed = static_cast<std::uint64_t>(number(flag, value));
    } else {
      throw std::invalid_argument("unknown flag '" + flag + "'\n" + kUsage);
    }
  }
  if (a.task.empty() || a.checkpoint.empty() || a.parameter.empty() || a.values.empty()) {
    throw std::invalid_argument(std::string("--task, --checkpoint, --parameter and --values are "
                                            "required\n") +
                                kUsage);
  }
  if (a.episodes < 1 || a.threads < 1) throw std::invalid_argument("--episodes, --threads >= 1");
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
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ppos_robustness: %s\n", e.what());
    return 1;
  }
}
