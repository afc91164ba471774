#pragma once
/// @file
/// Where a training run's progress log goes: ROS_INFO in the trainer node, stdout in ppos_train.

#include <functional>
#include <string>

namespace ppos::training {

enum class LogLevel { kInfo, kWarn, kError };

/// Receives one line of the log (no trailing newline), already prefixed with the program's name.
using LogSink = std::function<void(LogLevel, const std::string&)>;

}  // namespace ppos::training
