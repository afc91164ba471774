#pragma once
/// @file
/// The health of a simulator node (ppos_sim) over one diagnostic period, as plain values: the
/// node fills it under its own lock, diagnostic_conversion.hpp turns it into the status it
/// publishes on /diagnostics. ROS-free, so that the levels are tested without a roscore.

#include <cstdint>
#include <string>

namespace ppos::nodes {

/// Counts of a simulator node since it started (they survive its sessions).
struct SimCounts {
  std::uint64_t steps = 0;            ///< pool steps (each steps every environment once)
  std::uint64_t action_messages = 0;  ///< action messages received, applied or refused
  std::uint64_t refused_stale = 0;    ///< for another session or step than the current one
  std::uint64_t refused_invalid = 0;  ///< wrong size or a value the task refuses (non-finite)
  std::uint64_t refused_foreign = 0;  ///< published by another node than the session's trainer

  std::uint64_t refused() const { return refused_stale + refused_invalid + refused_foreign; }
  /// The counts between `earlier` and these.
  SimCounts since(const SimCounts& earlier) const {
    return {steps - earlier.steps, action_messages - earlier.action_messages,
            refused_stale - earlier.refused_stale, refused_invalid - earlier.refused_invalid,
            refused_foreign - earlier.refused_foreign};
  }
};

/// What a simulator node reports about itself once per diagnostic period.
struct SimHealth {
  std::string task;      ///< e.g. "InvertedPendulum"
  std::string node;      ///< its node name (or nodelet namespace), e.g. "/ppos_sim"
  bool lockstep = true;  ///< false: realtime mode (steps whether or not actions come)
  bool robot = false;    ///< robot mode: realtime, with a robot's topics
  int num_envs = 0;      ///< environments stepped together
  std::uint64_t session = 0;
  std::uint64_t step = 0;             ///< index of the last published observation in the session
  SimCounts total;                    ///< since the node started
  SimCounts period;                   ///< over the last period (total minus the previous report's)
  double period_seconds = 0.0;        ///< length of that period (wall clock)
  double seconds_since_action = 0.0;  ///< since the last applied action (or the start)
  double stall_seconds = 5.0;         ///< `~diagnostic_stall`: longer without an action warns
  std::string pool_error;             ///< why the pool failed (step or rebuild); "" : it did not

  /// Environment steps per second over the period (steps x environments).
  double env_steps_per_second() const {
    return period_seconds > 0.0 ? static_cast<double>(period.steps) * num_envs / period_seconds
                                : 0.0;
  }
  /// Action messages received per second over the period (in lockstep, one per step answered).
  double action_messages_per_second() const {
    return period_seconds > 0.0 ? static_cast<double>(period.action_messages) / period_seconds
                                : 0.0;
  }
};

}  // namespace ppos::nodes
