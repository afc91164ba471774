#pragma once

/// @file
/// Which joints a task's observation depends on: what a controller must measure on a robot to
/// compute the observation from the robot's state (MeasuredObservation).

#include <string>
#include <vector>

#include "ppos/envs/task.hpp"

namespace ppos::envs {

/// One joint whose state the observation reads, directly (its qpos or qvel entries) or through
/// the kinematics (the positions, orientations or velocities of the bodies below it).
struct ObservedJoint {
  int id = 0;              ///< model joint id
  std::string name;        ///< the model's name of it ("" for an unnamed joint)
  int type = mjJNT_HINGE;  ///< mjtJoint: free, ball, slide or hinge
  bool position = false;   ///< the observation depends on its position
  bool velocity = false;   ///< the observation depends on its velocity
};

/// The joints `task`'s observation depends on, in model order. A task file's (DescribedTask)
/// from its plan: the joints of its qpos and qvel terms (their exclusions left out); for body
/// and site positions, orientations and differences, the position of every joint between the
/// body and the world; for body velocities also their velocities; sensors and contact forces
/// read every joint. Any other task (the C++ tasks): every joint, position and velocity.
std::vector<ObservedJoint> observed_joints(const Task& task);

}  // namespace ppos::envs
