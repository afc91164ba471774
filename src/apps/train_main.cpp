/// @file
/// `ppos_train`: one training run in one process, without a roscore: an in-process EnvPool seeded
/// as ppos_sim seeds its pool, driven by the trainer node's training::StreamDriver (its run, its
/// checkpoints and progress log), writing the run bag and the episode bag as the node does
/// (same topics, types and contents: ppos/ros/run_bag.hpp, episode_bag.hpp).
///     ppos_train --task HalfCheetah --method ppos --seed 0 --bag /tmp/run.bag
/// Settings as train.launch: the preset's base.yaml and <task>.yaml, then --config FILE (each
/// read as rosparam load reads it: ppos/training/config_file.hpp), then the flags (the
/// training::TrainerSettings table's: ppos/training/train_command_line.hpp; --help, --settings).
/// Exit status 0 at the end of the budget, 1 on bad input, 3 when the checkpoint to resume cannot
/// be read, 130 / 143 after SIGINT / SIGTERM (the checkpoint and the bags are written first, also
/// in the middle of an evaluation, which the resumed run then runs first).

#include <ros/time.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/core/closest_name.hpp"
#include "ppos/envs/env_pool.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/ros/episode_bag.hpp"
#include "ppos/ros/run_bag.hpp"
#include "ppos/taskfile/task_file_loader.hpp"
#include "ppos/training/checkpoint_path.hpp"
#include "ppos/training/config_file.hpp"
#include "ppos/training/env_pool_stream.hpp"
#include "ppos/training/resume.hpp"
#include "ppos/training/stream_driver.hpp"
#include "ppos/training/train_command_line.hpp"
#include "ppos/training/trainer_settings.hpp"

namespace {

using namespace ppos;
using training::TrainerSettings;

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) {
  g_signal.store(sig);
}

/// The package's config directory: the source tree's, else the installed one.
std::string config_dir() {
  std::error_code ec;
  if (std::filesystem::is_directory(PPOS_SOURCE_CONFIG_DIR, ec)) return PPOS_SOURCE_CONFIG_DIR;
  return PPOS_INSTALL_CONFIG_DIR;
}

/// The simulator options of the preset (`<preset>/sim.yaml`, what train.launch gives ppos_sim).
envs::TaskOptions read_task_options(const std::string& preset) {
  const std::string path = config_dir() + (preset == "default" ? "" : "/" + preset) + "/sim.yaml";
  std::string text;
  if (std::filesystem::exists(path)) {
    for (const auto& [k, v] : training::read_config_file(path)) text += k + " = " + v.text + "\n";
  }
  try {
    return envs::parse_task_options(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

/// The settings of the flags over those of the preset's files and the user's (later keys
/// win), and the learner's settings the files give (PpoConfig keys, as text) with how the errors
/// of their later checks name each ("FILE:LINE:COLUMN: config key 'eps'"). An unknown key or a bad
/// value of the trainer's is an error naming the file, the line and the key (and the closest known
/// key).
TrainerSettings merge_settings(const training::TrainCommand& command,
                               std::map<std::string, std::string>& config,
                               std::map<std::string, std::string>& origins) {
  const TrainerSettings& flags = command.flags;
  TrainerSettings s;
  const std::set<std::string> run_keys = TrainerSettings::keys(training::kConfigFile);
  std::vector<std::string> known = core::PpoConfig::keys();
  known.insert(known.end(), run_keys.begin(), run_keys.end());
  const std::string dir = config_dir() + (flags.preset == "default" ? "" : "/" + flags.preset);
  std::map<std::string, training::ConfigValue> values;
  const std::string task_file = dir + "/" + training::task_label(flags.task) + ".yaml";
  const std::vector<std::string> tasks = envs::task_names();
  const bool registered = std::find(tasks.begin(), tasks.end(), flags.task) != tasks.end();
  for (const std::string& file : {dir + "/base.yaml", task_file, flags.config}) {
    if (file.empty()) continue;
    // A task file's own config is optional; a C++ task's is part of the preset.
    if (file == task_file && !registered && !std::filesystem::exists(file)) continue;
    for (const auto& [k, v] : training::read_config_file(file)) values[k] = v;
  }
  for (const auto& [key, value] : values) {
    const std::string what = value.origin + ": config key '" + key + "'";
    if (run_keys.count(key)) {
      s.set(key, value.text, what);
    } else if (std::find(known.begin(), known.end(), key) != known.end()) {
      config[key] = value.text;
      origins[key] = what;
    } else {
      throw std::invalid_argument(value.origin + ": unknown config key '" + key +
                                  "' (did you mean " + core::closest_name(key, known) + "?)");
    }
  }
  for (const auto& [key, value] : command.given) s.set(key, value, "--" + key);
  return s;
}

int run(const training::TrainCommand& command) {
  const training::LogSink log = [](training::LogLevel level, const std::string& line) {
    (level == training::LogLevel::kInfo ? std::cout : std::cerr) << line << std::endl;
  };
  std::map<std::string, std::string> config, origins;
  const TrainerSettings s = merge_settings(command, config, origins);
  envs::TaskOptions task_options = read_task_options(s.preset);
  task_options.randomise = s.randomise;
  envs::EnvPool pool(s.task, s.num_envs, s.threads, s.seed, s.model_dir,
                     task_options);  // as ppos_sim's
  const envs::Task& task = pool.task(0);
  training::SettingNames names;
  // A learner's setting by its flag when one gave it, else by its place in the config files.
  names.what = [&origins, &s](const std::string& key) {
    const training::TrainerSettingField* f = nullptr;
    for (const auto& field : TrainerSettings::fields()) f = field.name == key ? &field : f;
    const bool flagged = f && !f->flag.empty();
    if (origins.count(key) && !(flagged && s.given(key))) return origins.at(key);
    return flagged ? f->flag : "config key '" + key + "'";
  };
  names.how = [](const std::string& key, const std::string& value) {
    const bool boolean = key == "resume" || key == "overwrite";
    return "--" + key + (boolean ? "" : " " + value);
  };
  if (!s.checkpoint.empty()) training::check_writable_file(s.checkpoint, "--checkpoint");

  training::DriverSource source;
  source.simulators = {"/ppos_sim"};  // train.launch's: its episodes name it (train_parity.test)
  // A task file by its absolute path (or its name in the task search path), as ppos_sim names it.
  source.first.task = pool.task_reference();
  source.first.obs_dim = pool.obs_dim();
  source.first.act_dim = pool.act_dim();
  source.first.num_envs = pool.num_envs();
  source.first.action_low = task.action_low();
  source.first.action_high = task.action_high();
  source.first.reward_term_names = task.reward_term_names();
  source.first.task_options = envs::to_text(task_options);
  source.first.parameter_names = pool.episode_parameter_names();
  source.log_name = "ppos_train";
  source.update_threads = s.threads;  // the pool and the updates take turns: both get them all
  source.should_stop = [] { return g_signal.load() != 0; };
  // A new run takes the files' learner settings; a resumed one is the checkpoint's, and what
  // the flags give must match it.
  if (s.resume) config.clear();
  config["method"] = s.method;
  config["seed"] = std::to_string(s.seed);
  if (s.given("total_steps")) config["total_steps"] = std::to_string(s.total_steps);
  if (s.resume) config["alpha"] = s.alpha;
  source.config = config;
  const std::unique_ptr<training::StreamDriver> driving = make_driver(s, source, names, log);
  training::StreamDriver& driver = *driving;
  training::TrainingRun& run = driver.run();
  driver.join(0, source.first);

  std::unique_ptr<nodes::RunBagWriter> bag;
  if (!s.bag.empty()) {
    bag = std::make_unique<nodes::RunBagWriter>(s.bag);
    bag->write_run_info(run, ros::Time::now());
  }
  std::unique_ptr<nodes::EpisodeBagWriter> episode_bag;
  if (!s.episode_bag.empty() && run.evaluator()) {
    episode_bag = std::make_unique<nodes::EpisodeBagWriter>(
        s.episode_bag, run.evaluator()->pool().task(0).model());
  }
  // The bag is the nodes' of the one-simulator setup (train.launch), so its episodes name that
  // simulator: ppos_train's bag of a seed equals the nodes' (train_parity.test).
  const auto record = [&](const training::StepReport& report) {
    if (bag) bag->write(driver, report, ros::Time::now());
    for (const training::EvaluationReport& e : report.evaluations) {
      if (episode_bag && e.recording) episode_bag->write(*e.recording);
    }
  };
  log(training::LogLevel::kInfo, run.describe());
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  // An evaluation left undone by a stopped run is its epoch's: it comes first.
  const training::StepReport* report = &driver.start();
  record(*report);
  training::EnvPoolStream stream(pool);
  if (!report->run_over && !report->evaluation_interrupted) {
    for (const training::ObservationView* view = &stream.reset(); g_signal.load() == 0;) {
      report = &driver.step(0, *view);
      record(*report);
      if (report->run_over || report->evaluation_interrupted) break;
      if (!report->send) throw std::runtime_error("the learner refused a step of the pool");
      view = &stream.step(report->actions.actions);
    }
  }
  int status = 0;
  if (report->run_over) {
    if (!report->final_checkpoint) status = 1;
  } else {
    const int sig = g_signal.load();
    std::string message;
    log(training::LogLevel::kWarn, std::string("ppos_train: interrupted (") +
                                       (sig == SIGINT ? "SIGINT" : "SIGTERM") + ") at " +
                                       std::to_string(run.agent().env_steps()) + " steps");
    record(driver.settle());  // an evaluation beside the training: in the bag, then saved
    if (run.save(run.settings().checkpoint_path, &message))
      log(training::LogLevel::kInfo, "ppos_train: " + message);
    status = 128 + sig;
  }
  if (episode_bag) episode_bag->close();
  if (bag) {
    bag->close();
    log(training::LogLevel::kInfo, "ppos_train: run recorded in " + s.bag);
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const training::TrainCommand command = training::parse_train_command_line(argc, argv);
    if (!command.print.empty()) {
      std::cout << command.print;
      return 0;
    }
    ros::Time::init();                     // wall-clock stamps, no master
    taskfile::install_task_file_loader();  // --task may name a task file
    return run(command);
  } catch (const training::UnreadableCheckpoint& e) {
    std::cerr << "ppos_train: " << e.what() << "\n";
    return training::kUnreadableCheckpointStatus;
  } catch (const std::exception& e) {
    std::cerr << "ppos_train: " << e.what() << "\n";
    return 1;
  }
}
