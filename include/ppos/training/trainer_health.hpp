#pragma once
/// @file
/// The health of a trainer (ppos_trainer) as plain values: one SimulatorHealth per simulator it
/// trains from and one TrainerHealth for the run. training::StreamDriver keeps them;
/// diagnostic_conversion.hpp turns them into the statuses the node publishes on /diagnostics.
/// ROS-free, so that the levels are tested without a roscore.

#include <cstdint>
#include <string>

#include "ppos/training/training_run.hpp"

namespace ppos::training {

/// `part` of `whole` in percent (0 when `whole` is 0).
inline double percent(double part, double whole) {
  return whole > 0.0 ? 100.0 * part / whole : 0.0;
}

/// What the trainer knows of one simulator it trains from.
struct SimulatorHealth {
  std::string ns;              ///< namespace of its services, resolved (e.g. "/ppos_sim")
  std::string node;            ///< its node name (caller id), as its env_info gave it
  bool in_session = false;     ///< a session is being answered
  std::uint64_t session = 0;   ///< the session answered (when in_session)
  std::uint64_t answered = 0;  ///< observation messages answered with actions, all sessions
  /// Environment steps of the rollout being collected: from this simulator, from all of them.
  long rollout_samples = 0, rollout_total = 0;
  /// The same for the last rollout learned from (0 before the first update).
  long last_rollout_samples = 0, last_rollout_total = 0;
  double wait_seconds = 0.0;  ///< from sending it actions to its next observation, summed
  /// Its long steps (an update, an evaluation, the run's end) that found themselves in the
  /// thread that delivered the message and were handed to the spinner instead: another
  /// simulator's step had made them long after the delivery was decided.
  std::uint64_t deferred = 0;
  /// Its long steps run in the delivering thread (roscpp's network thread over TCPROS), which
  /// then read no message and answered no service for as long: 0 unless something is wrong.
  std::uint64_t long_steps_in_network_thread = 0;
  /// Its actions sent again because the simulator republished the step they answered.
  std::uint64_t resent = 0;
  /// Its steps refused because another node's actions produced them (two trainers answer the
  /// simulator), and that node (cleared by the next step of its own).
  std::uint64_t refused_other_trainer = 0;
  std::string driven_by;
  bool blocks = false;   ///< the trainer learns from several simulators (the keys below count)
  bool joined = false;   ///< its env_info has been received
  bool dropped = false;  ///< dropped from the rollout for its silence, not back yet
  double seconds_since_observation = 0.0;  ///< since its last observation (or the start)
  double stall_seconds = 5.0;              ///< `~stall_warning`: longer without one warns
  bool finished = false;                   ///< the run is over: silence is expected
  /// Why the trainer refuses it ("": it does not), e.g. it runs another task than the first.
  std::string error;

  double rollout_share() const { return percent(rollout_samples, rollout_total); }
  double last_rollout_share() const { return percent(last_rollout_samples, last_rollout_total); }
  bool stalled() const { return !finished && seconds_since_observation > stall_seconds; }
};

/// What the trainer reports about its run.
struct TrainerHealth {
  std::string task;             ///< e.g. "InvertedPendulum"
  std::string method;           ///< ppo, pporb or ppos
  long env_steps = 0;           ///< collected so far (resumed runs: the checkpoint's included)
  long period_env_steps = 0;    ///< collected over the last period
  double period_seconds = 0.0;  ///< length of that period (wall clock)
  RunTimes times;               ///< where the run's wall-clock time went
  long budget_used = 0, budget_total = 0;  ///< in budget_unit
  std::string budget_unit;                 ///< "env_steps" or "gradient_steps"
  /// Budget units spent per second since the node started training (0: none yet).
  double budget_per_second = 0.0;
  bool has_test_return = false;  ///< an evaluation has run
  long test_epoch = 0;           ///< the last evaluation's epoch
  double test_return = 0.0;      ///< its mean return
  bool finished = false;         ///< the budget is spent
  std::string error;             ///< why training stopped ("" : it did not)

  double env_steps_per_second() const {
    return period_seconds > 0.0 ? static_cast<double>(period_env_steps) / period_seconds : 0.0;
  }
  /// Estimated seconds until the budget is spent at budget_per_second; < 0: unknown.
  double seconds_to_budget() const {
    if (finished || budget_used >= budget_total) return 0.0;
    return budget_per_second > 0.0
               ? static_cast<double>(budget_total - budget_used) / budget_per_second
               : -1.0;
  }
};

}  // namespace ppos::training
