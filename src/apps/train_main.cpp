/// @file
/// `ppos_train`: one training run in one process, without a roscore: an in-process EnvPool seeded
/// as ppos_sim seeds its pool, the trainer node's training::TrainingRun, its checkpoints and
/// progress log, and the bag that train.launch records (same topics, types and contents).
///     ppos_train --task HalfCheetah --method ppos --seed 0 --bag /tmp/run.bag
/// Settings as train.launch: the preset's base.yaml and <task>.yaml, then --config FILE, then
/// the flags. Exit status 0 at the end of the budget, 1 on bad input, 3 when the checkpoint to
/// resume cannot be read, 130 / 143 after SIGINT / SIGTERM (the checkpoint and the bag are written
/// first, also in the middle of an evaluation, which the resumed run then runs first).

#include <ros/time.h>
#include <rosbag/bag.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/core/closest_name.hpp"
#include "ppos/envs/env_pool.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/ros/message_conversion.hpp"
#include "ppos/taskfile/task_file_loader.hpp"
#include "ppos/taskfile/task_search.hpp"
#include "ppos/training/alpha_setting.hpp"
#include "ppos/training/checkpoint_path.hpp"
#include "ppos/training/env_pool_stream.hpp"
#include "ppos/training/resume.hpp"
#include "ppos/training/training_run.hpp"

namespace {

using namespace ppos;

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) {
  g_signal.store(sig);
}

const char* kUsage =
    R"(Usage: ppos_train [--flag value ...]   one training run in one process (no roscore)
  --task NAME|FILE       HalfCheetah (default), Ant, Humanoid, Swimmer, Reacher, Hopper,
                         Walker2d, InvertedPendulum; a task file (path/to/robot.yaml), or the
                         name of one in $PPOS_TASK_PATH or the package's tasks/ (CartPoleSwingUp)
  --randomise B          true (default) or false: the task file's domain randomisation in the
                         training environments
  --test-randomise B     false (default) or true: also in the test environments
  --method M             ppo, pporb or ppos (default)
  --seed N               0 (default); the environments are seeded as ppos_sim seeds them
  --preset P             default (config/base.yaml + config/TASK.yaml) or paper (config/paper/);
                         a task file's config/NAME.yaml (NAME: its file's stem) is read if it
                         exists
  --config FILE          a YAML file of your own (flat `key: value`, keys as config/base.yaml),
                         loaded after the preset's two; not read with --resume
  --alpha A              default (alpha_ppos / alpha_pporb of the config), auto or a number
  --total-steps N        the budget (default: the config's; on --resume the checkpoint's)
  --epochs N             evaluations over the budget (100, or the config's `epochs`)
  --steps-per-epoch N    an evaluation every N units of the budget instead (0: use --epochs)
  --epoch-counting C     run (epochs divide the budget; default) or per_epoch (each epoch counts
                         its own total_steps / epochs from 0 and the run ends after the epochs:
                         the paper's Tianshou trainer; config key `epoch_counting`)
  --test-episodes N      per evaluation (the config's `test_episodes`, else 2)
  --test-policy P        deterministic (mean actions; default) or stochastic (sampled, as the
                         paper's trainer; config key `test_policy`)
  --test-threads N       threads stepping the test episodes (2)
  --num-envs N           training environments (8)
  --threads N            threads stepping them, and computing the updates (2)
  --bag FILE             record the run (run_info, episodes, updates, evaluations) as
                         train.launch's bag:=FILE does (empty: no bag)
  --checkpoint FILE      $ROS_HOME/ppos_TASK_METHOD_SEED[_PRESET][_aALPHA].ckpt (default; ROS_HOME
                         defaults to ~/.ros)
  --checkpoint-every N   updates between checkpoints (10; 0: only the final one)
  --resume               continue from the checkpoint (its settings; method, seed, alpha must match)
  --overwrite            start afresh even though the checkpoint exists (it is replaced); without
                         it or --resume an existing checkpoint is an error
  --progress FILE        the progress CSV, a row per update and per evaluation (default: beside
                         the checkpoint, CHECKPOINT without .ckpt + .progress.csv)
  --model-dir DIR        MJCF directory of the C++ tasks (default: the package's models/; a task
                         file names its own model)
  --help                 this text
)";

struct Options {
  std::string task = "HalfCheetah", method = "ppos", preset = "default", config_file,
              alpha = "default";
  std::uint64_t seed = 0;
  std::optional<long> total_steps;
  // Unset: the config files' values (the trainer's own keys there), else the defaults.
  std::optional<int> epochs, test_episodes;
  std::optional<long> steps_per_epoch;
  std::optional<std::string> test_policy, epoch_counting;
  int test_threads = 2, num_envs = 8, threads = 2;
  int checkpoint_every = 10;
  std::string bag, checkpoint, model_dir, progress;
  bool resume = false, overwrite = false;
  bool randomise = true, test_randomise = false;
};

bool parse_bool_flag(const std::string& flag, const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  throw std::invalid_argument(flag + " " + text + ": expected true or false");
}

/// The name a task goes by in file names (checkpoint, config/NAME.yaml): a task file's stem, or
/// the name given.
std::string task_label(const std::string& task) {
  return taskfile::is_task_file_path(task) ? std::filesystem::path(task).stem().string() : task;
}

/// Whether `task` is one of the C++ tasks (their config/TASK.yaml must exist).
bool is_registered(const std::string& task) {
  const std::vector<std::string> names = envs::task_names();
  return std::find(names.begin(), names.end(), task) != names.end();
}

long parse_integer(const std::string& flag, const std::string& text, long minimum) {
  std::size_t used = 0;
  long value = 0;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || value < minimum) {
    throw std::invalid_argument(flag + " " + text +
                                ": expected an integer >= " + std::to_string(minimum));
  }
  return value;
}

/// Returns nullopt for --help.
std::optional<Options> parse_flags(int argc, char** argv) {
  const std::vector<std::string> flags = {
      "--task",        "--method",         "--seed",      "--preset",          "--config",
      "--alpha",       "--total-steps",    "--epochs",    "--steps-per-epoch", "--test-episodes",
      "--test-policy", "--epoch-counting", "--overwrite", "--progress",        "--test-threads",
      "--num-envs",    "--threads",        "--bag",       "--checkpoint",      "--checkpoint-every",
      "--resume",      "--model-dir",      "--randomise", "--test-randomise",  "--help"};
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string flag = argv[i], value;
    const std::size_t eq = flag.find('=');
    bool inline_value = false;
    if (flag.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
      inline_value = true;
    }
    if (flag == "--help" || flag == "-h") return std::nullopt;
    if (flag == "--resume" || flag == "--overwrite") {
      (flag == "--resume" ? o.resume : o.overwrite) = true;
      continue;
    }
    if (std::find(flags.begin(), flags.end(), flag) == flags.end()) {
      throw std::invalid_argument("unknown flag '" + flag + "' (did you mean " +
                                  core::closest_name(flag, flags) + "?)");
    }
    if (!inline_value) {
      if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
      value = argv[++i];
    }
    if (flag == "--task")
      o.task = value;
    else if (flag == "--method")
      o.method = value;
    else if (flag == "--seed")
      o.seed = static_cast<std::uint64_t>(parse_integer(flag, value, 0));
    else if (flag == "--preset")
      o.preset = value;
    else if (flag == "--config")
      o.config_file = value;
    else if (flag == "--alpha")
      o.alpha = value;
    else if (flag == "--total-steps")
      o.total_steps = parse_integer(flag, value, 1);
    else if (flag == "--epochs")
      o.epochs = static_cast<int>(parse_integer(flag, value, 0));
    else if (flag == "--steps-per-epoch")
      o.steps_per_epoch = parse_integer(flag, value, 0);
    else if (flag == "--test-episodes")
      o.test_episodes = static_cast<int>(parse_integer(flag, value, 0));
    else if (flag == "--test-policy")
      o.test_policy = value;
    else if (flag == "--epoch-counting")
      o.epoch_counting = value;
    else if (flag == "--progress")
      o.progress = value;
    else if (flag == "--test-threads")
      o.test_threads = static_cast<int>(parse_integer(flag, value, 1));
    else if (flag == "--num-envs")
      o.num_envs = static_cast<int>(parse_integer(flag, value, 1));
    else if (flag == "--threads")
      o.threads = static_cast<int>(parse_integer(flag, value, 1));
    else if (flag == "--bag")
      o.bag = value;
    else if (flag == "--checkpoint")
      o.checkpoint = value;
    else if (flag == "--checkpoint-every")
      o.checkpoint_every = static_cast<int>(parse_integer(flag, value, 0));
    else if (flag == "--model-dir")
      o.model_dir = value;
    else if (flag == "--randomise")
      o.randomise = parse_bool_flag(flag, value);
    else if (flag == "--test-randomise")
      o.test_randomise = parse_bool_flag(flag, value);
  }
  if (o.preset != "default" && o.preset != "paper")
    throw std::invalid_argument("--preset " + o.preset + ": expected default or paper");
  if (o.resume && o.overwrite)
    throw std::invalid_argument("--resume and --overwrite: give one (continue, or start afresh)");
  return o;
}

/// The package's config directory: the source tree's, else the installed one.
std::string config_dir() {
  std::error_code ec;
  if (std::filesystem::is_directory(PPOS_SOURCE_CONFIG_DIR, ec)) return PPOS_SOURCE_CONFIG_DIR;
  return PPOS_INSTALL_CONFIG_DIR;
}

/// The flat YAML of config/*.yaml: `key: value` lines (a value may be a list `[a, b]`), '#'
/// comments. Values as PpoConfig::set() takes them (lists as "a,b"). yaml-cpp is not a
/// dependency of the package; these files use no other YAML.
std::map<std::string, std::string> read_flat_yaml(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read the config file '" + path + "'");
  std::map<std::string, std::string> out;
  const auto trim = [](std::string s) {
    const std::size_t b = s.find_first_not_of(" \t\r");
    const std::size_t e = s.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty() || line == "---") continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos || colon == 0) {
      throw std::invalid_argument(path + ":" + std::to_string(number) +
                                  ": expected `key: value`, got '" + line + "'");
    }
    const std::string key = trim(line.substr(0, colon));
    std::string value = trim(line.substr(colon + 1));
    if (value.size() >= 2 && value.front() == '[' && value.back() == ']') {
      std::string items;
      std::stringstream list(value.substr(1, value.size() - 2));
      for (std::string item; std::getline(list, item, ',');)
        items += (items.empty() ? "" : ",") + trim(item);
      value = items;
    } else if (value.size() >= 2 && (value.front() == '"' || value.front() == '\'') &&
               value.back() == value.front()) {
      value = value.substr(1, value.size() - 2);
    }
    out[key] = value;
  }
  return out;
}

/// Bag topics and connection headers as `rosbag record` writes them for train.launch.
class RunBag {
 public:
  explicit RunBag(const std::string& path) : path_(path) {
    // Like the recorder: BAG.active while it is written, renamed when closed, uncompressed
    // chunks of 4 KB (train.launch's --chunksize=4), so that a killed run keeps its messages.
    bag_.setCompression(rosbag::compression::Uncompressed);
    bag_.setChunkThreshold(4 * 1024);
    bag_.open(path_ + ".active", rosbag::bagmode::Write);  // throws naming it
  }
  ~RunBag() { close(); }
  /// Writes `msg` (its header.seq numbered per topic from 0, as a roscpp publisher does).
  template <typename M>
  void write(const std::string& topic, M msg, bool latched = false) {
    msg.header.seq = seq_[topic]++;
    const auto header = boost::make_shared<ros::M_string>(
        ros::M_string{{"callerid", "/ppos_trainer"},
                      {"topic", topic},
                      {"type", ros::message_traits::datatype<M>()},
                      {"md5sum", ros::message_traits::md5sum<M>()},
                      {"message_definition", ros::message_traits::definition<M>()}});
    if (latched) (*header)["latching"] = "1";
    bag_.write(topic, ros::Time::now(), msg, header);
  }
  void close() {
    if (!bag_.isOpen()) return;
    bag_.close();
    std::error_code ec;
    std::filesystem::rename(path_ + ".active", path_, ec);
  }

 private:
  std::string path_;
  rosbag::Bag bag_;
  std::map<std::string, std::uint32_t> seq_;
};

/// The trainer's own keys that a config file may hold besides PpoConfig's fields (as in the
/// trainer node's namespace): the per-task alphas and the evaluation protocol.
const std::vector<std::string> kRunKeys = {"alpha_ppos",      "alpha_pporb",    "epochs",
                                           "steps_per_epoch", "epoch_counting", "test_episodes",
                                           "test_policy"};

/// "run" (epochs divide the budget) or "per_epoch" (each counts its own: Tianshou's trainer).
bool parse_epoch_counting(const std::string& text) {
  if (text == "run") return false;
  if (text == "per_epoch") return true;
  throw std::invalid_argument("epoch_counting '" + text + "': expected run or per_epoch");
}

/// The preset's files and the user's, merged in order (later keys win).
std::map<std::string, std::string> read_config_files(const Options& o) {
  std::map<std::string, std::string> values;
  const std::string dir = config_dir() + (o.preset == "default" ? "" : "/" + o.preset);
  const std::string task_file = dir + "/" + task_label(o.task) + ".yaml";
  for (const std::string& file : {dir + "/base.yaml", task_file, o.config_file}) {
    if (file.empty()) continue;
    // A task file's own config is optional; a C++ task's is part of the preset.
    if (file == task_file && !is_registered(o.task) && !std::filesystem::exists(file)) continue;
    for (const auto& [k, v] : read_flat_yaml(file)) values[k] = v;
  }
  return values;
}

/// The simulator options of the preset (`<preset>/sim.yaml`, what train.launch gives ppos_sim).
envs::TaskOptions read_task_options(const Options& o) {
  const std::string path =
      config_dir() + (o.preset == "default" ? "" : "/" + o.preset) + "/sim.yaml";
  std::string text;
  if (std::filesystem::exists(path)) {
    for (const auto& [k, v] : read_flat_yaml(path)) text += k + " = " + v + "\n";
  }
  try {
    return envs::parse_task_options(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

/// A flag's value, else the config files', else `fallback`.
long setting(const std::optional<long>& flag, const std::map<std::string, std::string>& values,
             const std::string& key, long fallback) {
  if (flag) return *flag;
  const auto it = values.find(key);
  return it == values.end() ? fallback : parse_integer(key + " (config)", it->second, 0);
}

int run(const Options& o) {
  const training::LogSink log = [](training::LogLevel level, const std::string& line) {
    (level == training::LogLevel::kInfo ? std::cout : std::cerr) << line << std::endl;
  };
  envs::TaskOptions task_options = read_task_options(o);
  task_options.randomise = o.randomise;
  envs::EnvPool pool(o.task, o.num_envs, o.threads, o.seed, o.model_dir,
                     task_options);  // as ppos_sim's
  const envs::Task& task = pool.task(0);
  // A task file is named by its absolute path in the checkpoint and the test environments (or
  // by the name given, when found in the task search path).
  const std::string reference = pool.task_reference();
  // The run keys are read on resume too (the configuration is the checkpoint's, the protocol
  // the preset's); PpoConfig's keys only for a new run.
  const std::map<std::string, std::string> values = read_config_files(o);

  training::RunSettings settings;
  settings.task = reference;
  settings.randomise_tests = o.test_randomise;
  settings.reward_term_names = task.reward_term_names();
  settings.checkpoint_every = o.checkpoint_every;
  settings.schedule = core::EpochSchedule{
      static_cast<int>(
          setting(o.epochs ? std::optional<long>(*o.epochs) : std::nullopt, values, "epochs", 100)),
      setting(o.steps_per_epoch, values, "steps_per_epoch", 0)};
  const auto counting = values.find("epoch_counting");
  settings.schedule.per_epoch = parse_epoch_counting(
      o.epoch_counting ? *o.epoch_counting : (counting == values.end() ? "run" : counting->second));
  settings.test_episodes = static_cast<int>(
      setting(o.test_episodes ? std::optional<long>(*o.test_episodes) : std::nullopt, values,
              "test_episodes", 0));
  const auto policy_value = values.find("test_policy");
  settings.test_policy = evaluation::parse_test_policy(
      o.test_policy ? *o.test_policy
                    : (policy_value == values.end() ? "deterministic" : policy_value->second));
  settings.task_options = task_options;
  settings.test_threads = o.test_threads;
  settings.update_threads = o.threads;  // the pool and the updates take turns: both get them all
  settings.model_dir = o.model_dir;
  settings.log_name = "ppos_train";
  settings.checkpoint_path = o.checkpoint.empty()
                                 ? training::default_checkpoint_path(task_label(o.task), o.method,
                                                                     o.seed, o.preset, o.alpha)
                                 : o.checkpoint;
  training::check_writable_file(settings.checkpoint_path, "--checkpoint");
  if (!o.resume && !o.overwrite && std::filesystem::exists(settings.checkpoint_path)) {
    throw std::invalid_argument("the checkpoint '" + settings.checkpoint_path +
                                "' exists (an earlier run's): --resume continues it, --overwrite "
                                "replaces it, --checkpoint FILE starts one elsewhere");
  }
  settings.progress_path =
      o.progress.empty() ? training::progress_path_beside(settings.checkpoint_path) : o.progress;

  std::unique_ptr<training::TrainingRun> run;
  if (o.resume) {
    std::map<std::string, std::string> given{
        {"method", o.method}, {"seed", std::to_string(o.seed)}, {"alpha", o.alpha}};
    if (o.total_steps) given["total_steps"] = std::to_string(*o.total_steps);
    training::ResumedAgent resumed =
        training::resume_agent(settings.checkpoint_path, reference, pool.obs_dim(), pool.act_dim(),
                               pool.num_envs(), given, log, "ppos_train");
    settings.alpha_setting = resumed.alpha_setting;
    settings.resumed_metadata = resumed.metadata;
    run = std::make_unique<training::TrainingRun>(settings, std::move(resumed.agent), log);
  } else {
    std::vector<std::string> known = core::PpoConfig::keys();
    known.insert(known.end(), kRunKeys.begin(), kRunKeys.end());
    core::PpoConfig config;
    for (const auto& [key, value] : values) {
      if (key == "alpha" || std::find(kRunKeys.begin(), kRunKeys.end(), key) != kRunKeys.end())
        continue;
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        throw std::invalid_argument("unknown config key '" + key + "' (did you mean " +
                                    core::closest_name(key, known) + "?)");
      }
      config.set(key, value);  // throws naming the key
    }
    config.set("method", o.method);
    config.set("seed", std::to_string(o.seed));
    if (o.total_steps) config.total_steps = *o.total_steps;
    const auto value_of = [&](const char* key) {
      const auto it = values.find(key);
      return it == values.end() ? std::string() : it->second;
    };
    // --alpha wins over a config's `alpha`, as train.launch's alpha:= over the YAML's.
    training::apply_alpha_setting(config, o.alpha, value_of("alpha_ppos"), value_of("alpha_pporb"),
                                  pool.obs_dim(), "--alpha");
    config.num_envs = pool.num_envs();
    config.validate();
    settings.alpha_setting = o.alpha;
    const Eigen::Map<const core::Vector> low(task.action_low().data(), task.act_dim());
    const Eigen::Map<const core::Vector> high(task.action_high().data(), task.act_dim());
    run = std::make_unique<training::TrainingRun>(
        settings, core::PpoAgent(config, pool.obs_dim(), pool.act_dim(), low, high), log);
  }

  std::unique_ptr<RunBag> bag;
  if (!o.bag.empty()) bag = std::make_unique<RunBag>(o.bag);
  if (bag)
    bag->write("/ppos_trainer/run_info", nodes::run_info_message(*run, ros::Time::now()), true);
  log(training::LogLevel::kInfo, run->describe());
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto stopping = [] { return g_signal.load() != 0; };
  // An evaluation left undone by a stopped run is its epoch's: it comes first.
  bool interrupted = false;
  const auto evaluate = [&](long epoch) {
    try {
      const evaluation::EvaluationResult r = run->evaluate(epoch, {}, stopping);
      if (bag) {
        bag->write("/ppos_trainer/evaluations",
                   nodes::to_message(r, epoch, run->agent().env_steps(),
                                     run->agent().gradient_steps(), ros::Time::now()));
      }
    } catch (const evaluation::EvaluationInterrupted& e) {
      log(training::LogLevel::kWarn, "ppos_train: the evaluation of epoch " +
                                         std::to_string(epoch) + " was " + e.what() +
                                         "; the resumed run runs it first");
      interrupted = true;
    }
  };
  if (const long pending = run->pending_evaluation(); pending > 0) evaluate(pending);

  training::EnvPoolStream stream(pool);
  const core::EnvStepView* view = run->finished() || interrupted ? nullptr : &stream.reset();
  while (view != nullptr && g_signal.load() == 0) {
    const core::StepOutcome& out = run->step(*view);
    const ros::Time now = ros::Time::now();
    if (bag) {
      // The bag is the nodes' of the one-simulator setup (train.launch), so its episodes name
      // that simulator: ppos_train's bag of a seed equals the nodes' (train_parity.test).
      for (const core::EpisodeSummary& e : out)
        bag->write("/ppos_trainer/episodes",
                   nodes::to_message(e, settings.reward_term_names, now, "/ppos_sim"));
      if (out.update) {
        bag->write("/ppos_trainer/updates",
                   nodes::to_message(*out.update, out.steps_per_second, out.update_seconds,
                                     run->times(), now));
      }
    }
    if (out.evaluation_due) evaluate(out.epoch);
    if (interrupted) break;
    if (out.finished) break;
    view = &stream.step(*out.actions);
  }
  int status = 0;
  if (run->finished() && run->pending_evaluation() == 0) {
    if (!run->finish()) status = 1;
  } else {
    const int sig = g_signal.load();
    std::string message;
    log(training::LogLevel::kWarn, std::string("ppos_train: interrupted (") +
                                       (sig == SIGINT ? "SIGINT" : "SIGTERM") + ") at " +
                                       std::to_string(run->agent().env_steps()) + " steps");
    if (run->save(settings.checkpoint_path, &message))
      log(training::LogLevel::kInfo, "ppos_train: " + message);
    status = 128 + sig;
  }
  if (bag) {
    bag->close();
    log(training::LogLevel::kInfo, "ppos_train: run recorded in " + o.bag);
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::optional<Options> options = parse_flags(argc, argv);
    if (!options) {
      std::cout << kUsage;
      return 0;
    }
    ros::Time::init();  // wall-clock stamps, no master
    taskfile::install_task_file_loader();
    return run(*options);
  } catch (const training::UnreadableCheckpoint& e) {
    std::cerr << "ppos_train: " << e.what() << "\n";
    return training::kUnreadableCheckpointStatus;
  } catch (const std::exception& e) {
    std::cerr << "ppos_train: " << e.what() << "\n";
    return 1;
  }
}
