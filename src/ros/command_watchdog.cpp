// The controller's watchdog: the policy's command, a held safe one, or nothing.

#include "ppos/ros/command_watchdog.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ppos::nodes {

SafeCommand parse_safe_command(const std::string& text) {
  if (text == "zero") return SafeCommand::kZero;
  if (text == "last") return SafeCommand::kLast;
  throw std::invalid_argument("safe command '" + text + "': expected zero or last");
}

std::string to_string(SafeCommand command) {
  return command == SafeCommand::kZero ? "zero" : "last";
}

std::string to_string(WatchdogState state) {
  switch (state) {
    case WatchdogState::kDisabled:
      return "disabled";
    case WatchdogState::kWaiting:
      return "waiting for state";
    case WatchdogState::kRunning:
      return "running";
    case WatchdogState::kStale:
      return "state stale";
    case WatchdogState::kNotFinite:
      return "state not finite";
  }
  return "?";
}

CommandWatchdog::CommandWatchdog(int act_dim, double state_timeout, SafeCommand safe, bool enabled)
    : kind_(safe),
      state_timeout_(state_timeout),
      enabled_(enabled),
      safe_(static_cast<std::size_t>(std::max(0, act_dim)), 0.0),
      state_(enabled ? WatchdogState::kWaiting : WatchdogState::kDisabled) {
  if (!(state_timeout > 0.0) || !std::isfinite(state_timeout)) {
    throw std::invalid_argument("state timeout " + std::to_string(state_timeout) +
                                " s: expected a finite number > 0");
  }
}

void CommandWatchdog::set_enabled(bool enabled) {
  if (enabled_ && !enabled && sent_any_) disable_pending_ = true;
  if (!enabled_ && enabled) {
    disable_pending_ = false;
    sent_any_ = false;
  }
  enabled_ = enabled;
}

void CommandWatchdog::state_received(double now) {
  has_state_ = true;
  state_time_ = now;
}

double CommandWatchdog::state_age(double now) const {
  return has_state_ ? now - state_time_ : std::numeric_limits<double>::infinity();
}

WatchdogDecision CommandWatchdog::decide(double now, bool finite) {
  WatchdogDecision d;
  if (!enabled_) {
    d.state = WatchdogState::kDisabled;
    if (disable_pending_) d.send = WatchdogDecision::Send::kSafe;
    disable_pending_ = false;
  } else if (!has_state_) {
    d.state = WatchdogState::kWaiting;
  } else if (state_age(now) > state_timeout_) {
    d.state = WatchdogState::kStale;
    d.send = WatchdogDecision::Send::kSafe;
  } else if (!finite) {
    d.state = WatchdogState::kNotFinite;
    d.send = WatchdogDecision::Send::kSafe;
  } else {
    d.state = WatchdogState::kRunning;
    d.send = WatchdogDecision::Send::kPolicy;
  }
  if (d.send != WatchdogDecision::Send::kNothing && enabled_) sent_any_ = true;
  d.changed = d.state != state_;
  state_ = d.state;
  return d;
}

void CommandWatchdog::policy_sent(const double* command) {
  if (kind_ == SafeCommand::kLast) std::copy(command, command + safe_.size(), safe_.begin());
}

}  // namespace ppos::nodes
