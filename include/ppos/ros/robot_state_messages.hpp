#pragma once
/// @file
/// A simulated robot's state as a real robot's drivers publish it: sensor_msgs/JointState of
/// its hinge and slide joints (by the model's names) and nav_msgs/Odometry of its floating base
/// (the model's first free joint), what ppos_sim's robot mode publishes and
/// envs::MeasuredObservation reads back.

#include <mujoco/mujoco.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/JointState.h>

#include <string>
#include <vector>

namespace ppos::nodes {

/// The message layout of one model, built once (valid for every mjData of a model of that
/// layout).
class RobotStateMessages {
 public:
  /// `world_frame`: the odometry's frame; its child frame is `base_frame_prefix` + the base
  /// body's name (the tf frame of that body).
  /// Ball joints, which one value per joint cannot carry, and free joints after the first are
  /// left out: skipped() names them.
  RobotStateMessages(const mjModel* model, const std::string& world_frame,
                     const std::string& base_frame_prefix);

  /// Whether the model has a floating base (a free joint).
  bool has_base() const { return base_joint_ >= 0; }
  /// The joints left out of the messages.
  const std::vector<std::string>& skipped() const { return skipped_; }

  /// The joint state of `data`: name, position (qpos), velocity (qvel) and effort (the
  /// actuators' generalised force, qfrc_actuator) per joint, in model order.
  void fill_joint_state(const mjData* data, const ros::Time& stamp,
                        sensor_msgs::JointState& out) const;
  /// The floating base of `data`: the free joint's position and orientation in the world frame
  /// and its twist in the base's frame (the linear velocity rotated out of MuJoCo's world
  /// frame, the angular one as MuJoCo keeps it). Only with has_base().
  void fill_odometry(const mjData* data, const ros::Time& stamp, nav_msgs::Odometry& out) const;

 private:
  std::vector<int> qpos_, dofs_;  ///< of the hinge and slide joints
  std::vector<std::string> names_;
  int base_joint_ = -1;
  int base_qpos_ = 0, base_dof_ = 0;
  std::string world_frame_, base_frame_;
  std::vector<std::string> skipped_;
};

}  // namespace ppos::nodes
