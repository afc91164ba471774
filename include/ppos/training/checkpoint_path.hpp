#pragma once
/// @file
/// Where a run's checkpoint goes, checked before the run relies on it.

#include <cstdint>
#include <string>

namespace ppos::training {

/// $ROS_HOME (else $HOME/.ros, else ./.ros) /ppos_<task>_<method>_<seed>.ckpt: the default of
/// the trainer node and of ppos_train, and train.launch's.
std::string default_checkpoint_path(const std::string& task, const std::string& method,
                                    std::uint64_t seed);

/// Checks, before a run relies on it, that a file can be written at `path`: it is not a
/// directory or another non-regular file, its directory exists (it is created if missing), and a
/// temporary file next to it can be created and removed. Throws std::invalid_argument starting
/// with `what` (e.g. "parameter '/ppos_trainer/checkpoint'") and naming the path.
void check_writable_file(const std::string& path, const std::string& what);

}  // namespace ppos::training
