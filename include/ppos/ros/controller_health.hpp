#pragma once
/// @file
/// The health of ppos_policy's controller mode over one diagnostic period, as plain values:
/// the controller fills it under its own lock, diagnostic_conversion.hpp turns it into the
/// status it publishes on /diagnostics. ROS-free, so that the levels are tested without a
/// roscore.

#include <cstdint>
#include <string>

#include "ppos/ros/command_watchdog.hpp"

namespace ppos::nodes {

/// What a controller reports about itself once per diagnostic period.
struct ControllerHealth {
  std::string task;          ///< the task whose observation it builds
  std::string node;          ///< its node name, e.g. "/ppos_policy"
  std::string joint_states;  ///< resolved topics: the joint states it reads,
  std::string odometry;      ///< the odometry ("" when the task has no floating base),
  std::string command;       ///< the commands it publishes
  WatchdogState state = WatchdogState::kDisabled;
  bool enabled = false;
  double state_age = 0.0;      ///< seconds since the newest complete state (inf: none yet)
  double state_timeout = 0.0;  ///< `~state_timeout`
  SafeCommand safe = SafeCommand::kZero;
  double rate = 0.0;                  ///< commands per second while it sends
  std::uint64_t policy_commands = 0;  ///< since the start
  std::uint64_t safe_commands = 0;
  std::uint64_t holds = 0;  ///< times it started holding the safe command
  /// Why the last joint state or odometry could not be taken (a joint the observation needs
  /// is missing, ...), or why the policy failed; "" : none.
  std::string error;
};

}  // namespace ppos::nodes
