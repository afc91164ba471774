#pragma once
/// @file
/// `ppos_sim`: hosts N MuJoCo environments of one task and exchanges batched observations and
/// actions over ROS topics.

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <std_msgs/Float64MultiArray.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "ppos/EnvAction.h"
#include "ppos/EnvInfo.h"
#include "ppos/EnvObservation.h"
#include "ppos/Reset.h"
#include "ppos/core/episode_tracker.hpp"
#include "ppos/envs/env_pool.hpp"
#include "ppos/ros/immediate_callback_queue.hpp"
#include "ppos/ros/robot_state_messages.hpp"
#include "ppos/ros/sim_health.hpp"

namespace ppos::nodes {

/// The simulator node. Parameters (private namespace, default in brackets):
/// - `task` [HalfCheetah]: HalfCheetah, Ant, Humanoid, Swimmer, Reacher, Hopper, Walker2d or
///   InvertedPendulum.
/// - `num_envs` [8]: environments stepped together; `num_threads` [2]: threads stepping them.
/// - `seed` [0]: seed of the environments' random streams.
/// - `mode` [lockstep]: `lockstep`, each step waits for the action that answers it;
///   `realtime`, steps at the model's rate (times `realtime_factor` [1.0]) holding the last
///   action; `robot`, one environment as a robot: steps in real time (times
///   `realtime_factor`) holding the last command, with a robot's topics (below) instead of
///   observations and actions.
/// - `tf_rate` [20.0]: body poses broadcast per simulated second (0: none); `tf_envs` [1]:
///   environments whose bodies are broadcast (frames `<tf_prefix>envI/<body>`); `world_frame`
///   [world].
/// - `tf_prefix` [the node's namespace without its leading '/', and a trailing '/'; empty in
///   the root namespace]: prefix of every frame the node names (tf, markers, odometry), so that
///   simulators in two namespaces never broadcast the same frame: in /a, `a/env0/<body>`; in
///   /, `env0/<body>`. A '/' is appended when missing.
/// - `republish_period` [1.0]: lockstep, seconds after which an unanswered observation is
///   published again (so a late or restarted subscriber still gets it; 0: never).
/// - `zero_contact_forces` [false]: Ant/Humanoid contact forces read as zeros (mujoco-py
///   parity).
/// - `clamp_actions` [true]: clamp actions into the control ranges before the physics and the
///   rewards see them; false: Gym's MuJoCo semantics (raw actions, clamped by MuJoCo for the
///   forces only, the control cost of the raw value), the paper's (config/paper/sim.yaml).
/// - `model_dir` [the package's models/]: directory of the MJCF files.
/// - `publish_clock` [the value of /use_sim_time]: publish `/clock` from the simulation (one
///   simulator per system should).
/// - `lockstep_cpu` [-1]: CPU to pin the thread that answers actions in lockstep to (over
///   TCPROS roscpp's network thread; put the trainer's on the same CPU). -1: not pinned.
///   Leave it unset in a nodelet manager, where the delivering thread is the publisher's.
/// - `worker_cpus` [[]]: CPUs of the pool's worker threads, cycled (empty: not pinned).
/// - `trainer` [empty]: node name (caller id) of the only node whose actions are applied, in
///   every session and both modes; in a nodelet manager every nodelet publishes as the
///   manager, so give the manager's name. Empty: in lockstep, each session belongs to the
///   first node whose action it applies (logged); realtime takes anyone's.
///   Actions of any other node are refused, counted (`refused_foreign`) and logged.
/// - `visual_envs` [[0]]: environments whose geometry is published on `~robot_markers`
///   (visualization_msgs/MarkerArray, latched; one marker per geom in the frames
///   `<tf_prefix>envK/<body>`, marker namespace `envK`).
/// - `diagnostic_period` [1.0]: seconds between statuses on /diagnostics (wall clock);
///   `diagnostic_stall` [5.0]: seconds without an action after which the status warns.
///
/// Topics: publishes `observations` (ppos/EnvObservation, each naming the node whose actions
/// produced it), subscribes `actions` (ppos/EnvAction), publishes `/clock` when
/// `/use_sim_time` is true (stamps are then simulated time), and tf. An action message of the
/// session's trainer that says the run is over (`finished`) ends the simulator, and its
/// launch with it (launch_end.hpp).
/// Robot mode instead publishes, after every step, `joint_states` (sensor_msgs/JointState of
/// the hinge and slide joints by the model's names) and, for a model with a free joint,
/// `odom` (nav_msgs/Odometry of the floating base, frame `world_frame`, child frame
/// `<tf_prefix>env0/<body>`, twist in the child frame), subscribes `command`
/// (std_msgs/Float64MultiArray, act_dim values in actuator order, applied from the next step
/// until the next command; a command of another size or with NaN/Inf is refused and counted),
/// resets at the end of each episode (termination or time limit) and publishes the episode's
/// return on `~episodes` (ppos/Episode, env 0).
/// Services: `~env_info`, `~reset`. Health: a status on `/diagnostics` (diagnostic_updater;
/// keys and levels in diagnostic_conversion.hpp).
///
/// In lockstep the action callback runs in the thread that `lockstep_thread` names; the
/// other callbacks run on the node handle's queue; a mutex keeps them apart.
class SimNode {
 public:
  /// Builds the pool and starts. Throws std::exception (bad parameters, model errors).
  SimNode(ros::NodeHandle nh, ros::NodeHandle pnh,
          LockstepThread lockstep_thread = LockstepThread::kSpinner);
  ~SimNode();

 private:
  void on_action(const ros::MessageEvent<const EnvAction>& event);
  void on_command(const ros::MessageEvent<const std_msgs::Float64MultiArray>& event);
  bool on_env_info(EnvInfo::Request& req, EnvInfo::Response& res);
  bool on_reset(Reset::Request& req, Reset::Response& res);
  void on_realtime_tick(const ros::SteadyTimerEvent& event);
  void on_republish(const ros::SteadyTimerEvent& event);

  /// Starts a new session: resets every env and publishes the reset observation.
  void start_session();
  /// Steps the pool with `actions` [N x act_dim] and publishes the outcome.
  void step_and_publish(const double* actions);
  void publish_observation(bool is_reset);
  /// Robot mode: the joint state (and odometry) of env 0.
  void publish_robot_state();
  /// Robot mode: counts env 0's step in `batch_`, and publishes its episode when it ended.
  void account_robot_episode();
  void publish_clock_and_tf();
  /// Pins the pool's workers to worker_cpus_ (if any); throws naming the parameter.
  void pin_workers();
  /// The frame prefix of environment `env`'s bodies: `<tf_prefix>env<env>/`.
  std::string env_frame_prefix(int env) const;
  /// The node's health since the previous call (mutex_ held).
  SimHealth health();

  ros::NodeHandle nh_, pnh_;
  /// Held by every callback: the action callback may run in the delivering thread.
  std::mutex mutex_;
  std::unique_ptr<ImmediateCallbackQueue> action_queue_;  ///< LockstepThread::kDelivering only
  std::string task_name_;
  std::unique_ptr<envs::EnvPool> pool_;
  std::uint64_t seed_ = 0;
  std::string model_dir_;     ///< "": the package's models/
  std::string task_options_;  ///< envs::to_text() of its TaskOptions, for env_info
  /// The task's randomised parameters (EnvPool::episode_parameter_names(); a pool rebuilt on
  /// reset runs the same task): env_info's and every observation's, kept to allocate nothing.
  std::vector<std::string> parameter_names_;
  std::vector<int> worker_cpus_;  ///< CPUs of the pool's worker threads (empty: not pinned)
  bool lockstep_ = true;
  bool robot_ = false;  ///< robot mode (realtime stepping, a robot's topics)
  bool use_sim_time_ = false;
  bool publish_clock_ = false;

  ros::Publisher obs_pub_, clock_pub_;
  ros::Subscriber action_sub_;
  ros::ServiceServer info_srv_, reset_srv_;
  ros::SteadyTimer realtime_timer_, republish_timer_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  ros::Publisher markers_pub_;  ///< ~robot_markers, latched

  // Robot mode.
  std::unique_ptr<RobotStateMessages> robot_messages_;
  ros::Publisher joint_state_pub_, odom_pub_, episode_pub_;
  ros::Subscriber command_sub_;
  core::EpisodeTracker robot_episode_;

  std::uint64_t session_ = 0;
  std::uint64_t step_ = 0;  ///< index of the last published observation
  double sim_time_ = 0.0;   ///< seconds simulated in this node's lifetime
  envs::StepBatch batch_;
  std::vector<double> last_actions_;  ///< realtime mode: held between action messages
  bool last_was_reset_ = true;
  ros::SteadyTime last_publish_;
  double republish_period_ = 1.0;

  int tf_every_ = 0;  ///< steps between tf broadcasts (0: off)
  int tf_envs_ = 1;
  std::string world_frame_;
  std::string tf_prefix_;                              ///< `~tf_prefix`, normalised
  std::vector<std::vector<std::string>> body_frames_;  ///< per broadcast env, per body

  std::string trainer_;  ///< `~trainer`, resolved: the only node whose actions are taken
  std::string owner_;    ///< node answering this session (empty: not known yet)
  std::string driver_;   ///< whose actions produced the current step ("" : the reset's)
  bool ended_ = false;   ///< its trainer said the run is over

  std::uint64_t refused_stale_ = 0;
  std::uint64_t refused_invalid_ = 0;
  std::uint64_t refused_foreign_ = 0;

  // Health on /diagnostics.
  diagnostic_updater::Updater updater_;
  std::uint64_t steps_total_ = 0;      ///< pool steps in the node's lifetime
  std::uint64_t action_messages_ = 0;  ///< action messages received, applied or refused
  ros::SteadyTime last_action_;        ///< when an action was last applied (or the start)
  double diagnostic_stall_ = 5.0;
  std::string pool_error_;  ///< why the last rebuild of the pool failed ("" : it did not)
  SimCounts reported_;      ///< the counts of the previous status
  ros::SteadyTime reported_at_;
  ros::SteadyTimer diagnostic_timer_;  ///< last: stops first
};

}  // namespace ppos::nodes
