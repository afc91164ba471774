#include "ppos/ros/diagnostic_conversion.hpp"

#include <diagnostic_msgs/KeyValue.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace ppos::nodes {

namespace {

using diagnostic_msgs::DiagnosticStatus;

std::string fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

std::string hex(std::uint64_t value) {
  char text[32];
  std::snprintf(text, sizeof text, "%llx", static_cast<unsigned long long>(value));
  return text;
}

/// Replaces the values of a status, key by key, in the order added.
class Values {
 public:
  explicit Values(DiagnosticStatus& status) : status_(status) { status_.values.clear(); }
  Values& add(const std::string& key, const std::string& value) {
    diagnostic_msgs::KeyValue kv;
    kv.key = key;
    kv.value = value;
    status_.values.push_back(kv);
    return *this;
  }
  Values& add(const std::string& key, std::uint64_t value) {
    return add(key, std::to_string(value));
  }
  Values& add(const std::string& key, long value) { return add(key, std::to_string(value)); }
  Values& add(const std::string& key, int value) { return add(key, std::to_string(value)); }

 private:
  DiagnosticStatus& status_;
};

void set(DiagnosticStatus& status, std::uint8_t level, const std::string& message) {
  status.level = level;
  status.message = message;
}

}  // namespace

void fill_status(const SimHealth& h, DiagnosticStatus& status) {
  status.hardware_id = h.task + " in " + h.node;
  const std::uint64_t refused = h.period.refused();
  if (!h.pool_error.empty()) {
    set(status, DiagnosticStatus::ERROR, "the pool failed: " + h.pool_error);
  } else if (h.seconds_since_action > h.stall_seconds) {
    set(status, DiagnosticStatus::WARN,
        "no action for " + fixed(h.seconds_since_action, 1) + " s (diagnostic_stall " +
            fixed(h.stall_seconds, 1) + " s)" + (h.lockstep ? ": not stepping" : ""));
  } else if (refused > 0) {
    set(status, DiagnosticStatus::WARN,
        "refused " + std::to_string(refused) + " actions in the last " +
            fixed(h.period_seconds, 1) + " s (stale " + std::to_string(h.period.refused_stale) +
            ", invalid " + std::to_string(h.period.refused_invalid) + ", foreign " +
            std::to_string(h.period.refused_foreign) + ")");
  } else {
    set(status, DiagnosticStatus::OK,
        "stepping: " + fixed(h.env_steps_per_second(), 0) + " environment steps/s");
  }
  Values(status)
      .add("task", h.task)
      .add("mode", h.lockstep ? "lockstep" : (h.robot ? "robot" : "realtime"))
      .add("environments", h.num_envs)
      .add("session", hex(h.session))
      .add("step", h.step)
      .add("steps", h.total.steps)
      .add("environment steps/s", fixed(h.env_steps_per_second(), 1))
      .add("action messages/s", fixed(h.action_messages_per_second(), 1))
      .add("seconds since action", fixed(h.seconds_since_action, 1))
      .add("refused stale", h.period.refused_stale)
      .add("refused invalid", h.period.refused_invalid)
      .add("refused foreign", h.period.refused_foreign)
      .add("refused stale total", h.total.refused_stale)
      .add("refused invalid total", h.total.refused_invalid)
      .add("refused foreign total", h.total.refused_foreign)
      .add("pool error", h.pool_error);
}

void fill_status(const ControllerHealth& h, DiagnosticStatus& status) {
  status.hardware_id = h.task + " in " + h.node;
  const std::string age = std::isfinite(h.state_age) ? fixed(h.state_age, 3) : "none";
  const std::string holding = "holding the " + to_string(h.safe) + " command: ";
  if (!h.error.empty()) {
    set(status, DiagnosticStatus::ERROR,
        h.error + (h.state == WatchdogState::kStale ? "; " + holding + "state " + age + " s old"
                                                    : "; no command from it"));
  } else if (h.state == WatchdogState::kStale) {
    set(status, DiagnosticStatus::WARN,
        holding + "state " + age + " s old (state_timeout " + fixed(h.state_timeout, 3) + " s)");
  } else if (h.state == WatchdogState::kNotFinite) {
    set(status, DiagnosticStatus::WARN, holding + "the state is not finite");
  } else if (h.state == WatchdogState::kWaiting) {
    set(status, DiagnosticStatus::WARN,
        "enabled, waiting for a first state on " + h.joint_states +
            (h.odometry.empty() ? "" : " and " + h.odometry));
  } else if (h.state == WatchdogState::kRunning) {
    set(status, DiagnosticStatus::OK, "commanding at " + fixed(h.rate, 1) + " Hz");
  } else {
    set(status, DiagnosticStatus::OK, "disabled: no command sent");
  }
  Values(status)
      .add("task", h.task)
      .add("state", to_string(h.state))
      .add("enabled", h.enabled ? "true" : "false")
      .add("seconds since state", age)
      .add("state timeout s", fixed(h.state_timeout, 3))
      .add("safe command", to_string(h.safe))
      .add("rate Hz", fixed(h.rate, 2))
      .add("policy commands", h.policy_commands)
      .add("safe commands", h.safe_commands)
      .add("holds", h.holds)
      .add("joint states topic", h.joint_states)
      .add("odometry topic", h.odometry.empty() ? std::string("none") : h.odometry)
      .add("command topic", h.command)
      .add("error", h.error);
}

void fill_status(const training::SimulatorHealth& h, DiagnosticStatus& status) {
  status.hardware_id = h.ns;
  if (!h.error.empty()) {
    set(status, DiagnosticStatus::ERROR, "refused: " + h.error);
  } else if (!h.driven_by.empty()) {
    set(status, DiagnosticStatus::ERROR,
        "refused " + std::to_string(h.refused_other_trainer) + " steps driven by the actions of " +
            h.driven_by + " (another trainer answers this simulator)");
  } else if (h.stalled()) {
    set(status, DiagnosticStatus::WARN,
        "no observation for " + fixed(h.seconds_since_observation, 1) + " s (stall_warning " +
            fixed(h.stall_seconds, 1) + " s)");
  } else if (h.finished) {
    set(status, DiagnosticStatus::OK, "the run is finished");
  } else {
    // Just after an update the rollout being collected is empty: then the last one says more.
    set(status, DiagnosticStatus::OK,
        h.rollout_total > 0 || h.last_rollout_total == 0
            ? "answering: " + fixed(h.rollout_share(), 1) + "% of the rollout"
            : "answering: " + fixed(h.last_rollout_share(), 1) + "% of the last rollout");
  }
  const double per_step_ms = h.answered > 0 ? 1e3 * h.wait_seconds / h.answered : 0.0;
  Values values(status);
  values.add("node", h.node)
      .add("session", h.in_session ? hex(h.session) : "none")
      .add("steps answered", h.answered)
      .add("rollout samples", h.rollout_samples)
      .add("rollout share %", fixed(h.rollout_share(), 1))
      .add("last rollout samples", h.last_rollout_samples)
      .add("last rollout share %", fixed(h.last_rollout_share(), 1))
      .add("waiting s", fixed(h.wait_seconds, 2))
      .add("waiting per step ms", fixed(per_step_ms, 3))
      .add("long steps deferred", h.deferred)
      .add("long steps in network thread", h.long_steps_in_network_thread)
      .add("actions resent", h.resent)
      .add("steps driven by another node", h.refused_other_trainer)
      .add("seconds since observation", fixed(h.seconds_since_observation, 1));
  if (h.blocks) {
    values.add("dropped", h.dropped ? "true" : "false").add("joined", h.joined ? "true" : "false");
  }
}

void fill_status(const training::TrainerHealth& h, DiagnosticStatus& status) {
  status.hardware_id = h.method + " on " + h.task;
  using training::percent;
  const double used =
      percent(static_cast<double>(h.budget_used), static_cast<double>(h.budget_total));
  const double to_go = h.seconds_to_budget();
  if (!h.error.empty()) {
    set(status, DiagnosticStatus::ERROR, "stopped: " + h.error);
  } else if (h.finished) {
    set(status, DiagnosticStatus::OK, "finished: the budget is spent");
  } else {
    set(status, DiagnosticStatus::OK,
        "training: " + fixed(h.env_steps_per_second(), 0) + " environment steps/s, " +
            fixed(used, 1) + "% of the budget" +
            (to_go >= 0.0 ? ", " + fixed(to_go, 0) + " s to go" : ""));
  }
  // Milliseconds: a short evaluation (a few steps of a falling pendulum) takes less than 0.01 s.
  const training::RunTimes& t = h.times;
  const double all = t.total();
  Values(status)
      .add("task", h.task)
      .add("method", h.method)
      .add("environment steps", h.env_steps)
      .add("environment steps/s", fixed(h.env_steps_per_second(), 1))
      .add("simulator wait s", fixed(t.simulator, 3))
      .add("simulator wait %", fixed(percent(t.simulator, all), 1))
      .add("acting s", fixed(t.acting, 3))
      .add("acting %", fixed(percent(t.acting, all), 1))
      .add("updates s", fixed(t.updating, 3))
      .add("updates %", fixed(percent(t.updating, all), 1))
      .add("evaluations s", fixed(t.evaluating, 3))
      .add("evaluations %", fixed(percent(t.evaluating, all), 1))
      .add("budget unit", h.budget_unit)
      .add("budget used", h.budget_used)
      .add("budget", h.budget_total)
      .add("budget used %", fixed(used, 1))
      .add("time to budget s", to_go >= 0.0 ? fixed(to_go, 0) : std::string("unknown"))
      .add("test return", h.has_test_return ? fixed(h.test_return, 2) : std::string("none"))
      .add("test epoch", h.test_epoch)
      .add("error", h.error);
}

}  // namespace ppos::nodes
