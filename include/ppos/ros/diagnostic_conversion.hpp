#pragma once
/// @file
/// The nodes' health (sim_health.hpp, trainer_health.hpp) as diagnostic_msgs/DiagnosticStatus,
/// the ROS convention for node health that diagnostic_updater publishes on /diagnostics and
/// rqt_runtime_monitor shows. Every key and level is decided here, in one place, and tested
/// without a roscore. Each function fills the level, message, hardware id and values of
/// `status` and leaves its name alone (diagnostic_updater names it after its task).
///
/// Levels: OK while all is well; WARN when a node waits longer than its stall limit for its
/// peer or (simulator) refused actions in the last period; ERROR when it cannot go on (the
/// simulator's pool could not be built, the trainer stopped on an error, a simulator the
/// trainer refuses or whose steps another trainer drives).

#include <diagnostic_msgs/DiagnosticStatus.h>

#include "ppos/ros/controller_health.hpp"
#include "ppos/ros/sim_health.hpp"
#include "ppos/training/trainer_health.hpp"

namespace ppos::nodes {

/// A simulator node's own status: step rate, refused actions, session (hardware id: the task
/// and the node).
void fill_status(const SimHealth& health, diagnostic_msgs::DiagnosticStatus& status);

/// ppos_policy's controller mode: what it sends and why, the age of its state, its topics
/// (hardware id: the task and the node). ERROR when the state cannot be taken (a joint the
/// observation needs is missing) or the policy fails; WARN while it holds the safe command
/// or waits for a first state, enabled; OK while the policy drives or it is disabled.
void fill_status(const ControllerHealth& health, diagnostic_msgs::DiagnosticStatus& status);

/// The trainer's status of one simulator: its share of the rollout, the time waited on it,
/// its session (hardware id: its namespace).
void fill_status(const training::SimulatorHealth& health,
                 diagnostic_msgs::DiagnosticStatus& status);

/// The trainer's status of its run: step rate, time breakdown, budget, last test return
/// (hardware id: the method and task).
void fill_status(const training::TrainerHealth& health, diagnostic_msgs::DiagnosticStatus& status);

}  // namespace ppos::nodes
