#pragma once
/// @file
/// The trainer's own settings (besides the learner's, core::PpoConfig), in one table: the trainer
/// node's known parameters, ppos_train's flags and the reference documentation
/// (docs/trainer_settings.md) all come from it, and each value is checked once, where it is
/// read. Then make_run() builds the run (a new learner, or the checkpoint's) that both drive.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "ppos/training/log_sink.hpp"
#include "ppos/training/stream_driver.hpp"
#include "ppos/training/training_run.hpp"

namespace ppos::training {

/// Where a setting may be given (a bit set).
enum SettingPlace : unsigned {
  kNodeParameter = 1,  ///< a private parameter of the trainer node
  kTrainFlag = 2,      ///< a flag of ppos_train
  kConfigFile = 4,     ///< a key of the config files (config/*.yaml), read by both
};

/// The one list of the trainer's settings: X(type, name, default, codec, places, flag, doc) per
/// setting. The struct's members, set(), the documentation and the lists of known parameters
/// and flags are generated from it. `codec` names the parser and its check (trainer_settings.cpp);
/// `flag` is ppos_train's flag ("" : none). method, seed, total_steps and num_envs are learner
/// settings (PpoConfig) that ppos_train takes as flags; the node reads them as PpoConfig
/// parameters.
#define PPOS_TRAINING_TRAINER_SETTINGS(X)                                                          \
  X(std::string, task, "HalfCheetah", task, kTrainFlag, "--task",                                  \
    "the task: HalfCheetah, Ant, Humanoid, Swimmer, Reacher, Hopper, Walker2d, InvertedPendulum, " \
    "a task file (path/to/robot.yaml) or the name of one in $PPOS_TASK_PATH or the package's "     \
    "tasks/ (CartPoleSwingUp); the node trains its simulator's")                                   \
  X(bool, randomise, true, boolean, kTrainFlag, "--randomise",                                     \
    "a task file's domain randomisation in the training environments (--randomise=false: the "     \
    "nominal model; the node's simulator has its own ~randomise)")                                 \
  X(bool, randomise_tests, false, boolean, kNodeParameter | kTrainFlag, "--test-randomise",        \
    "a task file's domain randomisation in the test environments too (default: the nominal "       \
    "model)")                                                                                      \
  X(std::string, method, "ppos", text, kTrainFlag, "--method", "ppo, pporb or ppos")               \
  X(std::uint64_t, seed, 0, seed, kTrainFlag, "--seed",                                            \
    "the learner's seed; ppos_train seeds its environments as ppos_sim seeds them")                \
  X(std::string, preset, "default", preset, kTrainFlag, "--preset",                                \
    "default (config/base.yaml + config/TASK.yaml) or paper (config/paper/); a task file's "       \
    "config/NAME.yaml (NAME: its file's stem) is read if it exists")                               \
  X(std::string, config, "", text, kTrainFlag, "--config",                                         \
    "a YAML file of your own, keys as config/base.yaml, each a scalar or a list (block or flow), " \
    "read as train.launch's rosparam load reads it; loaded after the preset's two; not read with " \
    "--resume")                                                                                    \
  X(long, total_steps, 0, long_positive, kTrainFlag, "--total-steps",                              \
    "the budget (unset: the config's; on resume the checkpoint's)")                                \
  X(int, num_envs, 8, positive, kTrainFlag, "--num-envs", "training environments")                 \
  X(int, threads, 2, positive, kTrainFlag, "--threads",                                            \
    "threads stepping the environments, and computing the updates")                                \
  X(std::string, alpha, "default", alpha, kNodeParameter | kTrainFlag, "--alpha",                  \
    "default (alpha_ppos / alpha_pporb of the config; on resume the checkpoint's), auto "          \
    "(alpha(|O|) = 0.3333 exp(-0.0048 |O|)) or a number")                                          \
  X(std::string, alpha_ppos, "", text, kNodeParameter | kConfigFile, "",                           \
    "the task config's alpha of ppo and ppos, which alpha default stands for (empty: auto)")       \
  X(std::string, alpha_pporb, "", text, kNodeParameter | kConfigFile, "",                          \
    "the task config's alpha of pporb, which alpha default stands for (empty: 0.3)")               \
  X(int, epochs, 100, count, kNodeParameter | kTrainFlag | kConfigFile, "--epochs",                \
    "evaluations over the budget (0: none)")                                                       \
  X(long, steps_per_epoch, 0, long_count, kNodeParameter | kTrainFlag | kConfigFile,               \
    "--steps-per-epoch",                                                                           \
    "when > 0, an evaluation every that many units of the budget (its budget_unit) instead")       \
  X(std::string, epoch_counting, "run", epoch_counting, kNodeParameter | kTrainFlag | kConfigFile, \
    "--epoch-counting",                                                                            \
    "run (the epochs divide the budget) or per_epoch (each epoch counts its own total_steps / "    \
    "epochs from 0 and the run ends after the epochs: the paper's Tianshou trainer)")              \
  X(int, test_episodes, 0, count, kNodeParameter | kTrainFlag | kConfigFile, "--test-episodes",    \
    "test episodes per evaluation (0: 1, the default preset's)")                                   \
  X(std::string, test_policy, "deterministic", test_policy,                                        \
    kNodeParameter | kTrainFlag | kConfigFile, "--test-policy",                                    \
    "deterministic (mean actions from fixed initial states) or stochastic (sampled, fresh "        \
    "initial states: the paper's trainer); the test environments take the simulator's task "       \
    "options")                                                                                     \
  X(int, test_threads, 2, positive, kNodeParameter | kTrainFlag, "--test-threads",                 \
    "threads stepping the test episodes")                                                          \
  X(bool, background_evaluation, false, boolean, kNodeParameter | kTrainFlag,                      \
    "--background-evaluation",                                                                     \
    "evaluations on a thread of their own, at nice 19, beside the training, of the policy "        \
    "the epoch ended with: the same numbers, in less time where a core is idle")                   \
  X(int, num_threads, 0, count, kNodeParameter, "",                                                \
    "threads computing each update's gradients (0: the machine's cores; results are "              \
    "bit-identical for any count)")                                                                \
  X(std::string, model_dir, "", text, kNodeParameter | kTrainFlag, "--model-dir",                  \
    "MJCF directory of the environments (empty: the package's models/)")                           \
  X(std::string, checkpoint, "", text, kNodeParameter | kTrainFlag, "--checkpoint",                \
    "the run's checkpoint (empty: $ROS_HOME (~/.ros)/ppos_TASK_METHOD_SEED[_PRESET][_aALPHA]"      \
    ".ckpt); checked writable at start; an existing one is an error unless resume or overwrite")   \
  X(int, checkpoint_every, 10, count, kNodeParameter | kTrainFlag, "--checkpoint-every",           \
    "updates between periodic checkpoints (0: only the final one)")                                \
  X(std::string, checkpoint_dir, "", text, kNodeParameter, "",                                     \
    "the only directory ~save_checkpoint writes into (empty: the checkpoint's)")                   \
  X(bool, resume, false, boolean, kNodeParameter | kTrainFlag, "--resume",                         \
    "continue from the checkpoint, steps and all, with its configuration: a learner setting of "   \
    "another value is an error; total_steps, when given, replaces its budget")                     \
  X(bool, overwrite, false, boolean, kNodeParameter | kTrainFlag, "--overwrite",                   \
    "start afresh even though the checkpoint exists (it is replaced)")                             \
  X(std::string, progress, "", text, kNodeParameter | kTrainFlag, "--progress",                    \
    "the progress CSV, a row per update and per evaluation (empty: beside the checkpoint, "        \
    "CHECKPOINT without .ckpt + .progress.csv)")                                                   \
  X(std::string, bag, "", text, kNodeParameter | kTrainFlag, "--bag",                              \
    "the run's bag (run_info, episodes, updates, evaluations), written by the trainer itself "     \
    "(empty: none)")                                                                               \
  X(std::string, episode_bag, "", text, kNodeParameter | kTrainFlag, "--episode-bag",              \
    "bag receiving test episode 0 of every record_every-th evaluation, step by step, on the "      \
    "simulated timeline (for rosbag play and ppos_render; empty: none)")                           \
  X(int, record_every, 10, positive, kNodeParameter | kTrainFlag, "--record-every",                \
    "evaluations between recorded test episodes")                                                  \
  X(std::string, sim, "ppos_sim", text, kNodeParameter, "",                                        \
    "namespace of the simulator's services (the one-entry form of sims)")                          \
  X(std::vector<std::string>, sims, {}, names, kNodeParameter, "",                                 \
    "namespaces of the simulators' services; K > 1: each is a block of the learner (all the same " \
    "task) and the rollout is rollout_steps x num_envs samples (num_envs: K x the first "          \
    "simulator's) whichever give them; a listed one that is not up joins when it appears")         \
  X(double, sim_timeout, 5.0, seconds, kNodeParameter, "",                                         \
    "with K > 1, seconds a simulator may leave actions unanswered before it is dropped from the "  \
    "rollout (taken back as a new session when it publishes again)")                               \
  X(bool, shutdown_when_done, true, boolean, kNodeParameter, "",                                   \
    "at the end of the budget, tell the simulators that the run is over (they end) and end the "   \
    "node and its launch")                                                                         \
  X(double, stall_warning, 5.0, seconds, kNodeParameter, "",                                       \
    "seconds without observations before a warning (log and /diagnostics)")                        \
  X(double, diagnostic_period, 1.0, seconds, kNodeParameter, "",                                   \
    "seconds between statuses on /diagnostics (wall clock)")                                       \
  X(int, lockstep_cpu, -1, cpu, kNodeParameter, "",                                                \
    "CPU to pin the thread that answers observations to (over TCPROS roscpp's network thread; "    \
    "for a simulator nodelet of the same manager the link's own thread, which also steps it); "    \
    "-1: not pinned")

/// One setting as the documentation shows it.
struct TrainerSettingField {
  std::string name;           ///< parameter and config key
  std::string flag;           ///< ppos_train's flag ("" : none)
  unsigned places = 0;        ///< SettingPlace bits
  std::string default_value;  ///< as text
  std::string doc;
  bool boolean = false;  ///< a flag without a value (--resume)
};

/// The trainer's settings: one member per line of PPOS_TRAINING_TRAINER_SETTINGS.
struct TrainerSettings {
#define PPOS_TRAINING_TRAINER_SETTINGS_MEMBER(type, name, default_value, codec, places, flag, doc) \
  type name = default_value;
  PPOS_TRAINING_TRAINER_SETTINGS(PPOS_TRAINING_TRAINER_SETTINGS_MEMBER)
#undef PPOS_TRAINING_TRAINER_SETTINGS_MEMBER

  /// Sets `key` from text (as a parameter or a config file gives it; lists comma-separated).
  /// Throws std::invalid_argument starting with `what` (e.g. "parameter '/ppos_trainer/epochs'")
  /// for a value out of its range ("... must be >= 0, got -1") or an unknown key.
  void set(const std::string& key, const std::string& value, const std::string& what);
  /// True when `key` was set (a flag, a parameter or a config file gave it).
  bool given(const std::string& key) const {
    return given_.count(key) > 0;
  }

  /// Every setting, in the table's order.
  static const std::vector<TrainerSettingField>& fields();
  /// The names of the settings that may be given at `place`.
  static std::set<std::string> keys(SettingPlace place);
  /// The setting of ppos_train's flag `flag` ("--epochs"), or nullptr.
  static const TrainerSettingField* of_flag(const std::string& flag);
  /// The reference documentation (docs/trainer_settings.md): a table of every setting.
  static std::string reference();

  /// The run's evaluation schedule (epochs, steps_per_epoch, epoch_counting).
  core::EpochSchedule schedule() const;

 private:
  std::set<std::string> given_;
};

/// How the caller names a setting in a message: the node a parameter ("resume:=true" for the
/// user, "parameter '/ppos_trainer/checkpoint'" in an error), ppos_train a flag.
struct SettingNames {
  std::function<std::string(const std::string& key)> what;  ///< "parameter '/ns/key'", "--key"
  /// How the user sets `key` to `value`: "resume:=true", "--resume".
  std::function<std::string(const std::string& key, const std::string& value)> how;
};

/// What a run is built from besides the settings.
struct RunSource {
  SimulatorInfo sim;  ///< what the (first) simulator runs
  /// The rollout's width: a new learner's num_envs; on resume the width asked (<= 0: the
  /// checkpoint's, whatever it is).
  int num_envs = 0;
  /// The learner's settings given (PpoConfig keys, as text): over the defaults for a new run;
  /// on resume each must match the checkpoint's (resume_conflicts()).
  std::map<std::string, std::string> config;
  std::string log_name;    ///< "ppos_trainer", "ppos_train"
  int update_threads = 1;  ///< RunSettings::update_threads
};

/// The run of `settings` (a new learner, or settings.resume's checkpoint) on `source`: the
/// checkpoint path (settings.checkpoint or the default one, checked writable; an existing one
/// refused unless resume or overwrite), the progress file, the test environments of the
/// simulator's task options. Throws std::invalid_argument naming the setting at fault (through
/// `names`), what resume_agent() throws.
std::unique_ptr<TrainingRun> make_run(const TrainerSettings& settings, const RunSource& source,
                                      const SettingNames& names, const LogSink& log);

/// What a driver is built from besides the settings: the simulators and the first of them that
/// answered (whose task the run learns), the learner's settings given, and the names.
struct DriverSource {
  std::vector<std::string> simulators;  ///< their names (namespaces), in the order of their indices
  SimulatorInfo first;                  ///< what the first to answer runs
  std::map<std::string, std::string> config;  ///< RunSource::config
  std::string self;                           ///< the trainer's caller id (DriverSettings::self)
  std::string log_name;                       ///< "ppos_trainer", "ppos_train"
  int update_threads = 1;                     ///< RunSettings::update_threads
  std::function<bool()> should_stop;          ///< DriverSettings::should_stop
};

/// The driver of `settings`' run (make_run()) on `source.simulators`. The rollout is the
/// simulator's width; with several simulators each is a block of the learner and the rollout
/// rollout_steps x num_envs samples (the num_envs given, else K x the first simulator's); a
/// resumed learner keeps its width (the num_envs given with several, else any), and one
/// simulator of another width is its one block. Throws what make_run() throws.
std::unique_ptr<StreamDriver> make_driver(const TrainerSettings& settings,
                                          const DriverSource& source, const SettingNames& names,
                                          const LogSink& log);

}  // namespace ppos::training
