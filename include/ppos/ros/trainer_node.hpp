#pragma once
/// @file
/// `ppos_trainer`: learns online from a simulator node with PPO, PPORB or PPOS and serves its
/// deterministic policy while it trains.

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosbag/bag.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "ppos/EnvAction.h"
#include "ppos/EnvInfo.h"
#include "ppos/EnvObservation.h"
#include "ppos/GetAction.h"
#include "ppos/SaveCheckpoint.h"
#include "ppos/ros/immediate_callback_queue.hpp"
#include "ppos/ros/lockstep_stream.hpp"
#include "ppos/ros/trainer_health.hpp"
#include "ppos/training/training_run.hpp"

namespace ppos::nodes {

/// The trainer node: the stream protocol (LockstepStream), publishing, parameters, services and
/// threads around one training::TrainingRun, which does the rest (schedules, checkpoints,
/// progress log). Parameters (private namespace, default in brackets): every field of
/// core::PpoConfig (see config/base.yaml: `method`, `eps`, `seed`, `total_steps`, ...), and
/// - `sims` [[ppos_sim]]: namespaces of the simulators' services (`sim`: the one-entry form;
///   both set is an error). Observations are learned from each simulator's node only (the
///   caller id its env_info names); those of any other publisher are refused, counted
///   (`~env_info` refused_foreign) and logged. Each simulator's topics are the ones its
///   env_info names (an old simulator's: `observations` and `actions`). With one entry the
///   trainer steps in lockstep with it (core::OnlineTrainer::step(view)); with K > 1 each is a
///   block of the learner (step(block, view)), all running the same task, and the rollout is
///   rollout_steps x `num_envs` samples (`num_envs` [K x the first simulator's]) whichever
///   simulators give them. A listed simulator that is not up at start joins when it appears.
/// - `sim_timeout` [5.0]: with K > 1, seconds a simulator may leave actions unanswered before
///   it is dropped from the rollout (with a warning); it is taken back as a new session when
///   it publishes again.
/// - `alpha` [default]: `default` (alpha_ppos or alpha_pporb of the task config), `auto`
///   (alpha(|O|) = 0.3333 exp(-0.0048 |O|)) or a number.
/// - `checkpoint` [$ROS_HOME (~/.ros)/ppos_<task>_<method>_<seed>[_a<alpha>].ckpt];
///   `checkpoint_every` [10]: updates between periodic checkpoints (0: none); the path is
///   checked writable at start. An existing checkpoint is an error unless `resume` or
///   `overwrite` [false] is set. `checkpoint_dir` [the checkpoint's directory]: the only
///   directory `~save_checkpoint` writes into. `progress` [beside the checkpoint,
///   .progress.csv]: the progress file (training::ProgressFile).
/// - `epoch_counting` [run]: run (the epochs divide the budget) or per_epoch (each epoch counts
///   its own total_steps / epochs and the run ends after `epochs`: the paper's trainer).
/// - `test_policy` [deterministic]: the evaluations' actions, deterministic or stochastic (the
///   paper's; PolicyEvaluator); the test environments take the simulator's task options.
///   `resume` [false]: continue from `checkpoint`, steps and all, with its configuration: a
///   PpoConfig parameter of another value (method, seed, alpha unless `default`, ...) is an
///   error; `total_steps`, when set, replaces the checkpoint's budget (with a warning). Any
///   number of simulators resumes any checkpoint: the rollout keeps its width (`num_envs`, an
///   error when given otherwise with K > 1); one simulator of another width is its one block.
/// - `shutdown_when_done` [true]: stop the node after total_steps.
/// - `stall_warning` [5.0]: seconds without observations before a warning (log and
///   /diagnostics).
/// - `diagnostic_period` [1.0]: seconds between statuses on /diagnostics (wall clock).
/// - `lockstep_cpu` [-1]: CPU to pin the thread that answers observations to (over TCPROS
///   roscpp's network thread), the simulator's `lockstep_cpu`. -1: not pinned; leave it
///   unset in a nodelet manager.
/// - `epochs` [100]: evaluations over the budget (0: none); `steps_per_epoch` [0]: when > 0,
///   an evaluation every that many units of the budget (its budget_unit) instead;
///   `test_episodes` [0: sized to the
///   budget, total_steps / 25,000 within 5..100]: deterministic test episodes per evaluation;
///   `test_threads` [2]: threads stepping them; `model_dir` [the package's models/]: their MJCF
///   directory.
/// - `num_threads` [the machine's cores]: threads computing each update's gradients (results
///   are bit-identical for any count).
/// - `episode_bag` [empty]: bag receiving test episode 0 of every `record_every` [10]-th
///   evaluation, step by step, on the simulated timeline (for rosbag play).
///
/// Any other parameter in the private namespace is an error at start, naming the closest known
/// key; so are negative counts (`epochs`, `checkpoint_every`, `test_episodes`, ...) and alpha.
///
/// Evaluations run on test environments of the trainer's own (seeded apart from the
/// simulator's), with the training normaliser statistics frozen, after every
/// total_steps / epochs steps. Topics: subscribes `observations`, publishes `actions`,
/// `~episodes` (ppos/Episode), `~updates` (ppos/UpdateStats), `~evaluations`
/// (ppos/Evaluation), `~run_info` (ppos/RunInfo, latched).
/// Services: `~get_action` (ppos/GetAction), `~save_checkpoint`, `~env_info`.
/// Health: on `/diagnostics` (diagnostic_updater), a status per simulator and one for the run
/// (keys and levels in diagnostic_conversion.hpp).
class TrainerNode {
 public:
  /// Waits for the simulator's env_info, builds (or resumes) the learner and starts. With
  /// LockstepThread::kDelivering, observations are answered in the thread that delivers them
  /// (roscpp's network thread over TCPROS), except the steps that update or evaluate, which
  /// run on the node handle's queue.
  TrainerNode(ros::NodeHandle nh, ros::NodeHandle pnh,
              LockstepThread lockstep_thread = LockstepThread::kSpinner);
  ~TrainerNode();

  /// True once the step budget has been spent.
  bool finished() const { return run_ && run_->finished(); }

 private:
  /// One simulator the trainer learns from: its stream, topics and health.
  struct Simulator {
    std::string ns;  ///< namespace of its services, resolved
    std::string info_service, reset_service;
    bool known = false;  ///< its env_info has been received (then `env` is valid)
    EnvInfo::Response env;
    int block = -1;         ///< its block of the learner; -1: lockstep (one simulator)
    LockstepStream stream;  ///< its session and last step answered
    ros::Subscriber sub;
    ros::Publisher action_pub;
    /// The last actions sent (agent_mutex_ held), sent again when the simulator republishes
    /// the step they answer: they were lost on the way (a connection not yet made, a dropped
    /// one), and the simulator would wait for them forever.
    EnvAction::ConstPtr last_actions;
    std::uint64_t resent = 0;  ///< actions sent again so far (agent_mutex_ held)
    std::unique_ptr<ImmediateCallbackQueue> queue;  ///< LockstepThread::kDelivering only
    std::atomic<bool> long_step_next{false};        ///< divert its next observation
    std::atomic<std::int64_t> last_obs_ns{0};       ///< steady time of its last observation
    std::atomic<bool> stalled{false};
    /// Set when it is dropped: its observation callback forgets the stream before the next
    /// message (LockstepStream is the callback's alone).
    std::atomic<bool> lose_stream{false};
    // Guarded by agent_mutex_:
    SimulatorHealth health;
    std::int64_t actions_sent_ns = -1;  ///< steady time its last actions were sent (-1: none)
    bool dropped = false;               ///< dropped for its silence, not yet back
  };

  /// handle_observation(), with any exception turned into abort_run().
  void on_observation(Simulator& sim, const ros::MessageEvent<const EnvObservation>& event);
  void handle_observation(Simulator& sim, const ros::MessageEvent<const EnvObservation>& event);
  /// Saves the checkpoint, closes the episode bag and shuts the node down (a step failed in a
  /// way the stream cannot go on from).
  void abort_run(const std::string& why);
  /// Subscribes to and advertises `sim`'s topics (its env_info known); with blocks, adds its
  /// block first (agent_mutex_ not held).
  void connect(Simulator& sim, LockstepThread lockstep_thread);
  /// Throws naming `sim` when it runs another task, dimensions or action bounds than env_.
  void check_same_task(const Simulator& sim) const;
  /// With blocks: polls the env_info of the simulators not up yet and connects those that are.
  void on_join_timer(const ros::SteadyTimerEvent& event);
  /// Recomputes every simulator's long_step_next (agent_mutex_ held).
  void update_long_step_flags();
  bool on_get_action(GetAction::Request& req, GetAction::Response& res);
  bool on_save_checkpoint(SaveCheckpoint::Request& req, SaveCheckpoint::Response& res);
  bool on_env_info(EnvInfo::Request& req, EnvInfo::Response& res);
  void on_watchdog(const ros::SteadyTimerEvent& event);

  /// Every key the private namespace may hold: PpoConfig's fields and the node's own.
  static std::set<std::string> known_parameters();
  /// The private int parameter `key` (`fallback` when unset); throws naming it below `minimum`.
  int read_at_least(const std::string& key, int fallback, int minimum) const;
  core::PpoConfig load_config(const EnvInfo::Response& info);
  /// Runs the evaluation of `epoch` and publishes it (an error is logged, the run goes on).
  void evaluate(long epoch);
  void record_step(int t, const envs::Task& task, const double* obs, const double* action,
                   double reward, bool terminated, bool truncated);
  void finish();
  /// Asks the simulator for fresh episodes, from the node handle's queue (a service call
  /// must not be made in roscpp's network thread).
  void request_sim_reset(const Simulator& sim);
  /// Adds the statuses of the simulator and the run to updater_ and starts their timer.
  void start_diagnostics();
  /// The run's health since the previous call (agent_mutex_ held).
  TrainerHealth health();

  ros::NodeHandle nh_, pnh_;
  ros::NodeHandle service_nh_;  ///< on its own queue and thread: answers during updates
  ros::CallbackQueue service_queue_;
  std::unique_ptr<ros::AsyncSpinner> service_spinner_;

  EnvInfo::Response env_;  ///< what the (first) simulator runs: every one runs the same
  std::vector<std::unique_ptr<Simulator>> sims_;
  bool blocks_ = false;  ///< K > 1: each simulator is a block of the learner
  LockstepThread lockstep_thread_ = LockstepThread::kSpinner;
  double sim_timeout_ = 5.0;
  ros::SteadyTimer join_timer_;
  std::unique_ptr<training::TrainingRun> run_;
  std::mutex agent_mutex_;  ///< held while the learner steps or is saved
  /// A long step (update, evaluation, the end) holds agent_mutex_: every simulator's
  /// observation goes to the spinner, so that roscpp's network thread, which would wait for
  /// the lock, goes on reading messages and service calls (get_action) meanwhile.
  std::atomic<bool> long_step_running_{false};
  std::string checkpoint_path_;
  std::string checkpoint_dir_;  ///< where ~save_checkpoint may write
  bool shutdown_when_done_ = true;
  std::string alpha_setting_;

  ros::Publisher episode_pub_, update_pub_, run_info_pub_, evaluation_pub_;

  // Recording of test episodes.
  std::unique_ptr<rosbag::Bag> episode_bag_;
  int record_every_ = 10;
  ros::Time bag_time_;                    ///< simulated timeline of the episode bag
  std::vector<std::string> eval_frames_;  ///< tf frame per body of the test environment
  ros::ServiceServer get_action_srv_, save_srv_, info_srv_;
  ros::SteadyTimer watchdog_;

  double stall_warning_ = 5.0;

  // get_action answers from its own copy of the latest snapshot (service thread only).
  std::shared_ptr<const core::DeterministicPolicy> served_source_;
  core::DeterministicPolicy served_;

  // Health on /diagnostics; the counters are guarded by agent_mutex_.
  diagnostic_updater::Updater updater_;
  TrainerHealth run_health_;     ///< test return and error, kept up to date
  long reported_env_steps_ = 0;  ///< at the previous status
  ros::SteadyTime reported_at_;
  long started_budget_ = 0;  ///< budget used when the node started training
  ros::SteadyTime started_at_;
  ros::SteadyTimer diagnostic_timer_;  ///< last: stops first
};

}  // namespace ppos::nodes
