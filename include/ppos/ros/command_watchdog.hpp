#pragma once
/// @file
/// The decision of a policy driving a robot, at each tick of its control rate: send the
/// policy's command, hold a safe one, or send nothing. ROS-free (times are plain seconds of a
/// steady clock), so that the rules are tested without a roscore; the controller mode of
/// ppos_policy (PolicyController) asks it at every tick.
///
/// Rules: nothing is sent while disabled or before the first complete state; while enabled,
/// a state older than the timeout, or one that is not finite, holds the safe command (zeros,
/// or the last command the policy sent) at every tick, and the policy's commands resume with
/// the first fresh, finite state. Disabling sends the safe command once (a joint-group
/// controller keeps the last command it got: it then keeps the safe one), then nothing.

#include <string>
#include <vector>

namespace ppos::nodes {

/// What the watchdog holds when the state cannot be trusted.
enum class SafeCommand {
  kZero,  ///< zeros (for effort or velocity commands: no push)
  kLast,  ///< the last command the policy sent (for position commands: stay), zeros before any
};

/// Parses "zero" or "last"; throws std::invalid_argument naming the value otherwise.
SafeCommand parse_safe_command(const std::string& text);
std::string to_string(SafeCommand command);

/// Why the watchdog decided as it did.
enum class WatchdogState {
  kDisabled,   ///< the enable service says no
  kWaiting,    ///< enabled, no complete state yet
  kRunning,    ///< the policy drives
  kStale,      ///< the newest state is older than the timeout: holding
  kNotFinite,  ///< the newest state (or the observation of it) is not finite: holding
};
std::string to_string(WatchdogState state);

/// What to send at one tick.
struct WatchdogDecision {
  enum class Send { kNothing, kPolicy, kSafe } send = Send::kNothing;
  WatchdogState state = WatchdogState::kDisabled;
  bool changed = false;  ///< the state differs from the previous tick's
};

/// See the file comment. Not thread-safe.
class CommandWatchdog {
 public:
  /// `act_dim` values per command; a state older than `state_timeout` seconds is stale (> 0,
  /// else std::invalid_argument naming the value).
  CommandWatchdog(int act_dim, double state_timeout, SafeCommand safe, bool enabled);

  /// Enables or disables; disabling after a command was sent sends the safe command once.
  void set_enabled(bool enabled);
  bool enabled() const { return enabled_; }

  /// A complete state arrived at `now` (seconds).
  void state_received(double now);
  /// Seconds between `now` and the newest state (infinity before any).
  double state_age(double now) const;
  bool has_state() const { return has_state_; }

  /// The decision at `now`; `finite`: whether the newest state and its observation are.
  WatchdogDecision decide(double now, bool finite);

  /// The policy's command [act_dim] that was sent after a kPolicy decision (the kLast command).
  void policy_sent(const double* command);
  /// The command a kSafe decision sends [act_dim].
  const std::vector<double>& safe_command() const { return safe_; }

  double state_timeout() const { return state_timeout_; }
  SafeCommand safe_kind() const { return kind_; }
  WatchdogState state() const { return state_; }

 private:
  SafeCommand kind_;
  double state_timeout_;
  bool enabled_;
  bool has_state_ = false;
  bool disable_pending_ = false;  ///< disabled since the last command: send the safe one once
  bool sent_any_ = false;         ///< a command went out since the last enable
  double state_time_ = 0.0;
  std::vector<double> safe_;
  WatchdogState state_;
};

}  // namespace ppos::nodes
