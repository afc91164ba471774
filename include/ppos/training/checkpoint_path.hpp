#pragma once
/// @file
/// Where a run's checkpoint goes, checked before the run relies on it.

#include <cstdint>
#include <string>

namespace ppos::training {

/// The name a task goes by in file names (checkpoints, config/NAME.yaml): a task file's stem
/// ("/home/me/robot.yaml" -> "robot"), or the task's name.
std::string task_label(const std::string& task);

/// $ROS_HOME (else $HOME/.ros, else ./.ros) /ppos_<task>_<method>_<seed>[_<preset>][_a<alpha>]
/// .ckpt (task: task_label()): the default of the trainer node and of ppos_train, and
/// train.launch's. The preset (unless "default") and the alpha setting (unless "default", and not
/// for ppo, which has none) are part of the name, so that runs of one task, method and seed under
/// other settings do not share a checkpoint.
std::string default_checkpoint_path(const std::string& task, const std::string& method,
                                    std::uint64_t seed, const std::string& preset = "default",
                                    const std::string& alpha = "default");

/// Why `path` is not a file directly or indirectly inside `directory` ("" when it is): both are
/// resolved (symbolic links, "..") as far as they exist, so that neither can lead outside.
std::string outside_directory(const std::string& path, const std::string& directory);

/// The progress file beside checkpoint `path`: `path` without its `.ckpt` + `.progress.csv`.
std::string progress_path_beside(const std::string& checkpoint_path);

/// Checks, before a run relies on it, that a file can be written at `path`: it is not a
/// directory or another non-regular file, its directory exists (it is created if missing), and a
/// temporary file next to it can be created and removed. Throws std::invalid_argument starting
/// with `what` (e.g. "parameter '/ppos_trainer/checkpoint'") and naming the path.
void check_writable_file(const std::string& path, const std::string& what);

}  // namespace ppos::training
