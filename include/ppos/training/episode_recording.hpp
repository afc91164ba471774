#pragma once
/// @file
/// A test episode recorded step by step during an evaluation (test environment 0): what an
/// episode bag holds (ppos/ros/episode_bag.hpp writes it), without ROS.

#include <string>
#include <vector>

#include "ppos/envs/task.hpp"

namespace ppos::training {

/// One step of a recorded episode: the observation reached, the action that led to it, its
/// reward and end flags, and (unless the episode ended there, when the environment has been
/// reset already) the state reached: MuJoCo's qpos and qvel and every body's world pose.
struct RecordedStep {
  int t = 0;  ///< step index within the episode (0: the reset observation, no action)
  std::vector<double> observation;
  std::vector<double> action;  ///< empty at t = 0
  double reward = 0.0;
  bool terminated = false, truncated = false;
  bool has_state = false;  ///< false on the episode's last step
  std::vector<double> qpos, qvel;
  std::vector<double> xpos, xquat;  ///< [nbody x 3], [nbody x 4] (MuJoCo's layout, body 0 too)

  bool done() const { return terminated || truncated; }
};

/// The steps of one recorded test episode, in order.
struct EpisodeRecording {
  std::string task;
  double dt = 0.0;  ///< simulated seconds per step
  std::vector<RecordedStep> steps;

  void clear() { steps.clear(); }
  /// Appends step t of test environment `task` as an evaluation::StepObserver sees it.
  void add(int t, const envs::Task& task, const double* obs, const double* action, double reward,
           bool terminated, bool truncated);
};

}  // namespace ppos::training
