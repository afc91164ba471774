#pragma once

/// @file
/// A task's observation computed from a robot's measured state: joint positions and velocities
/// by joint name (what a sensor_msgs/JointState carries) and, where the observation needs a
/// floating base, the pose and twist of the model's free joint (what a nav_msgs/Odometry
/// carries). The measurements go into qpos and qvel of the task's own model, and the task's own
/// observation code computes the observation (Task::observe_state), so that any task, a task
/// file included, runs on a robot whose joints carry the model's names, with no code.

#include <memory>
#include <string>
#include <vector>

#include "ppos/envs/observed_joints.hpp"
#include "ppos/envs/task.hpp"

namespace ppos::envs {

/// The measured state of one robot and the observation of it. Joints the observation does not
/// depend on stay at the model's qpos0 and zero velocity. Not thread-safe.
class MeasuredObservation {
 public:
  /// Takes a task built on the nominal model (TaskOptions::randomise false: no noise). Throws
  /// std::invalid_argument naming the task and the joint when the observation depends on a ball
  /// joint (one value per joint cannot carry it), on an unnamed joint, or on more than one free
  /// joint.
  explicit MeasuredObservation(std::unique_ptr<Task> task);

  const Task& task() const { return *task_; }
  /// The hinge and slide joints to measure by name, in model order.
  const std::vector<ObservedJoint>& joints() const { return joints_; }
  /// The free joint to measure as a floating base, or null when the observation needs none.
  const ObservedJoint* base() const { return base_.empty() ? nullptr : &base_.front(); }

  /// Takes the measurements of a joint state: `position` and `velocity` hold one value per entry
  /// of `names`, or are empty (not measured). Names that are not in joints() are ignored. Returns
  /// "" when every joint of joints() was there with what the observation needs of it, otherwise
  /// what is missing, naming the first joint at fault (e.g. "joint 'hinge' is missing"), and
  /// changes nothing.
  std::string set_joints(const std::vector<std::string>& names, const std::vector<double>& position,
                         const std::vector<double>& velocity);

  /// Takes the floating base's measurements: `position` [3] in the world frame, `orientation`
  /// [4] a unit quaternion (w, x, y, z) from the base's frame to the world frame, `linear` [3]
  /// and `angular` [3] velocities in the base's frame (nav_msgs/Odometry's twist, in its child
  /// frame). MuJoCo's free joint keeps the linear velocity in the world frame: it is rotated.
  /// No effect without base().
  void set_base(const double* position, const double* orientation, const double* linear,
                const double* angular);

  /// Whether every measured value is finite.
  bool finite() const;

  /// Writes the observation of the measured state to `obs` [obs_dim], with `previous_action`
  /// [act_dim] (null: zeros) where the observation holds the previous action.
  void observe(const double* previous_action, double* obs);

  /// The state set so far: qpos [nq], qvel [nv].
  const std::vector<double>& qpos() const { return qpos_; }
  const std::vector<double>& qvel() const { return qvel_; }

 private:
  std::unique_ptr<Task> task_;
  std::vector<ObservedJoint> joints_;
  std::vector<ObservedJoint> base_;  ///< none or one
  std::vector<double> qpos_, qvel_;
  std::vector<std::string> names_;  ///< the names of the last joint state taken
  std::vector<int> entries_;        ///< [joints_] their entries in it (-1: absent)
};

}  // namespace ppos::envs
