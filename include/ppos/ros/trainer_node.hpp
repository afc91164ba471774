#pragma once
/// @file
/// `ppos_trainer`: learns online from simulator nodes with PPO, PPORB or PPOS and serves its
/// deterministic policy while it trains.

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "ppos/EnvAction.h"
#include "ppos/EnvInfo.h"
#include "ppos/EnvObservation.h"
#include "ppos/GetAction.h"
#include "ppos/SaveCheckpoint.h"
#include "ppos/ros/episode_bag.hpp"
#include "ppos/ros/run_bag.hpp"
#include "ppos/ros/simulator_link.hpp"
#include "ppos/training/stream_driver.hpp"
#include "ppos/training/trainer_settings.hpp"

namespace ppos::nodes {

/// The trainer node: ROS around one training::StreamDriver, which decides everything else
/// (the stream protocol, joins and drops, health, evaluations, checkpoints, the run's end).
/// The node reads its parameters, subscribes and advertises, runs the threads, converts
/// (message_conversion.hpp) and publishes.
///
/// Parameters (private namespace): every field of core::PpoConfig (config/base.yaml) and the
/// trainer's own settings (training::TrainerSettings; docs/trainer_settings.md). Any other
/// parameter in the private namespace is an error at start, naming the closest known key.
///
/// Topics: per simulator, subscribes its observations and publishes its actions (the topics
/// its env_info names); publishes `~episodes` (ppos/Episode), `~updates` (ppos/UpdateStats),
/// `~evaluations` (ppos/Evaluation), `~run_info` (ppos/RunInfo, latched), and writes the same to
/// the run bag (`bag`) itself. Services: `~get_action`, `~save_checkpoint`, `~env_info`.
/// Health: on `/diagnostics`, a status per simulator and one for the run.
///
/// Threads: observations are stamped where they are delivered (roscpp's network thread over
/// TCPROS) and, with LockstepThread::kDelivering, answered there, except the steps that update,
/// evaluate or end the run, which run on the node handle's queue (the spinner), as every step
/// does with kSpinner. A simulator in the same process (kDelivering, a nodelet of the same
/// manager) is answered, every step, on a lockstep thread of its link's own, where its action
/// callback then steps it too (SimulatorLink::connect()). The services have a thread of their own
/// (get_action answers during updates), and so has each simulator for the service calls the trainer
/// makes to it (env_info while it is not up, reset): a simulator that never answers stalls only its
/// own.
///
/// At the end of the budget (shutdown_when_done), the trainer writes its final checkpoint,
/// completes its bags, answers the simulators' next steps with EnvAction::finished (they end)
/// and ends, with its launch (launch_end.hpp), once they are gone.
class TrainerNode {
 public:
  /// Reads the parameters, waits for a simulator's env_info, builds (or resumes) the run and
  /// starts. Throws std::invalid_argument naming a bad parameter.
  TrainerNode(ros::NodeHandle nh, ros::NodeHandle pnh,
              LockstepThread lockstep_thread = LockstepThread::kSpinner);
  ~TrainerNode();

  /// True once the step budget has been spent.
  bool finished() const;

 private:
  /// Joins `sim` to the run and subscribes to it; false when it is refused (another task).
  bool connect(SimulatorLink& sim, const EnvInfo::Response& info);
  /// Where the message is delivered: answers it there or hands it to the spinner.
  void on_message(SimulatorLink& sim, const ros::MessageEvent<const EnvObservation>& event,
                  std::int64_t received_ns);
  void defer(SimulatorLink& sim, const ros::MessageEvent<const EnvObservation>& event,
             std::int64_t received_ns);
  void handle(SimulatorLink& sim, const ros::MessageEvent<const EnvObservation>& event,
              std::int64_t received_ns, bool here);
  /// Publishes and bags what a driver call did (the lock held: the report is the driver's).
  /// Returns the answer to send, if any.
  EnvAction::ConstPtr record(const training::StepReport& report, const ros::Time& stamp);
  /// The run bag's and the episode bag's part of record().
  void record_in_bags(const training::StepReport& report, const ros::Time& now);
  void end_of_run();
  void update_long_step_flags();
  void abort_run(const std::string& why);
  void on_watchdog(const ros::SteadyTimerEvent& event);
  bool on_get_action(GetAction::Request& req, GetAction::Response& res);
  bool on_save_checkpoint(SaveCheckpoint::Request& req, SaveCheckpoint::Response& res);
  bool on_env_info(EnvInfo::Request& req, EnvInfo::Response& res);
  void start_diagnostics();

  ros::NodeHandle nh_, pnh_;
  ros::NodeHandle service_nh_;  ///< on its own queue and thread: answers during updates
  ros::CallbackQueue service_queue_;
  std::unique_ptr<ros::AsyncSpinner> service_spinner_;
  training::TrainerSettings settings_;
  LockstepThread lockstep_thread_ = LockstepThread::kSpinner;
  int lockstep_cpu_ = -1;  ///< ~lockstep_cpu, read once at start (-1: not pinned)

  /// Guards driver_ (and the run), the bags and the publishing order of a step.
  std::mutex mutex_;
  std::unique_ptr<training::StreamDriver> driver_;
  std::unique_ptr<RunBagWriter> run_bag_;
  std::unique_ptr<EpisodeBagWriter> episode_bag_;
  /// A long step (update, evaluation, the end) holds mutex_: every simulator's observation goes
  /// to the spinner meanwhile, so that the delivering thread goes on reading.
  std::atomic<bool> long_step_running_{false};
  /// Set first by the destructor: no observation is handled or deferred after it.
  std::atomic<bool> closing_{false};
  EnvInfo::Response env_;  ///< what the first simulator runs (~env_info), set before the services
  std::string checkpoint_dir_;
  /// After what their threads' callbacks use, so that they stop first.
  std::unique_ptr<SimulatorLinks> sims_;

  ros::Publisher episode_pub_, update_pub_, run_info_pub_, evaluation_pub_;
  ros::ServiceServer get_action_srv_, save_srv_, info_srv_;
  ros::SteadyTimer watchdog_, end_timer_;
  ros::SteadyTime end_deadline_;

  // get_action answers from its own copy of the latest snapshot (service thread only).
  std::shared_ptr<const core::DeterministicPolicy> served_source_;
  core::DeterministicPolicy served_;

  diagnostic_updater::Updater updater_;
  ros::SteadyTimer diagnostic_timer_;  ///< last: stops first
};

}  // namespace ppos::nodes
