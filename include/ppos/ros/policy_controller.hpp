#pragma once
/// @file
/// ppos_policy's controller mode: the policy driving a robot (or any simulator) through a
/// robot's standard topics. The observation is built from the robot's joint states (and the
/// odometry of its floating base, where the observation needs one) by the model's joint names,
/// with the task's own observation code (envs::MeasuredObservation), so that pointing it at a
/// robot is a matter of topic names; the command goes out as ros_control's joint-group command
/// type at the task's control rate, within the action bounds, under a watchdog
/// (CommandWatchdog).

#include <diagnostic_updater/diagnostic_updater.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/SetBool.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "ppos/core/deterministic_policy.hpp"
#include "ppos/envs/measured_observation.hpp"
#include "ppos/ros/command_watchdog.hpp"
#include "ppos/ros/controller_health.hpp"

namespace ppos::nodes {

/// The controller. Parameters (the policy node's private namespace, default in brackets):
/// - `task` [the checkpoint's]: the task (a name or a task file) whose observation is built;
///   `model_dir` [the package's models/]; `zero_contact_forces` [false] as ppos_sim's.
/// - `rate` [1 / (timestep x frame_skip)]: commands per second, the task's control rate.
/// - `state_timeout` [3 control periods]: seconds after which the newest state is stale.
/// - `safe_command` [zero]: what a stale or non-finite state holds: `zero` or `last` (the
///   last command of the policy).
/// - `enabled` [false]: whether commands go out from the start (else after `~enable`).
///
/// Topics (relative to the node's namespace, remappable): subscribes `joint_states`
/// (sensor_msgs/JointState) and, where the observation needs a floating base, `odom`
/// (nav_msgs/Odometry: the pose of the model's free joint in the world frame, the twist in the
/// base's frame); publishes `command` (std_msgs/Float64MultiArray: act_dim values in the
/// model's actuator order, clipped to the control ranges). Service `~enable`
/// (std_srvs/SetBool). Health: a status on /diagnostics (diagnostic_conversion.hpp).
///
/// A joint state that lacks a joint the observation needs is refused (ROS_ERROR and an ERROR
/// status naming the joint): until a complete state has come no command is sent, and a state
/// that stops being complete goes stale. Joints the task does not know are ignored. The state
/// is as old as its oldest topic, timed on arrival (steady clock).
class PolicyController {
 public:
  /// `policy`: the checkpoint's (copied); `task`: the checkpoint's task; `checkpoint`: its
  /// path, for messages. Throws std::exception naming the parameter or the task at fault.
  PolicyController(ros::NodeHandle nh, ros::NodeHandle pnh, const core::DeterministicPolicy& policy,
                   const std::string& task, const std::string& checkpoint);
  ~PolicyController();

 private:
  void on_joint_state(const sensor_msgs::JointState::ConstPtr& msg);
  void on_odometry(const nav_msgs::Odometry::ConstPtr& msg);
  void on_tick(const ros::SteadyTimerEvent& event);
  bool on_enable(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res);
  /// Tells the watchdog that the state is complete and how old (mutex_ held).
  void state_updated();
  void publish(const std::vector<double>& command);
  ControllerHealth health();

  ros::NodeHandle nh_, pnh_;
  std::mutex mutex_;  ///< a nodelet manager's callbacks may run in several threads
  std::unique_ptr<envs::MeasuredObservation> measured_;
  core::DeterministicPolicy policy_;
  std::unique_ptr<CommandWatchdog> watchdog_;
  double rate_ = 0.0;
  std::vector<double> obs_, command_, previous_, low_, high_;

  bool joints_seen_ = false, base_seen_ = false;
  double joints_time_ = 0.0, base_time_ = 0.0;  ///< steady seconds of their arrival
  std::string joint_error_;                     ///< the last joint state's fault ("" : none)
  std::string policy_error_;
  std::uint64_t policy_commands_ = 0, safe_commands_ = 0, holds_ = 0;

  ros::Subscriber joint_sub_, odom_sub_;
  ros::Publisher command_pub_;
  ros::ServiceServer enable_srv_;
  ros::SteadyTimer timer_;
  diagnostic_updater::Updater updater_;
  ros::SteadyTimer diagnostic_timer_;  ///< last: stops first
};

}  // namespace ppos::nodes
