#pragma once
/// @file
/// Options of the task suite that change what an environment computes, and their text form
/// (a simulator reports its options so that a trainer's test environments are the same kind).

#include <map>
#include <string>

namespace ppos::envs {

/// Options common to all tasks; a task ignores the ones that do not concern it.
struct TaskOptions {
  /// Ant, Humanoid: report the external contact forces `cfrc_ext` as zeros (in the observation
  /// and the contact cost), as mujoco-py 2.x did under the paper's "-v2" stack. The default
  /// (false) computes them with mj_rnePostConstraint after the substeps, as Gymnasium v4 does.
  bool zero_contact_forces = false;
  /// Time limit in steps; 0 keeps the task's default (1000; Reacher 50).
  int max_episode_steps = 0;
  /// Clamp each action into the actuator's control range before writing it to mjData::ctrl
  /// (the default: rewards see the clamped value). false: write the raw action, as Gym's MuJoCo
  /// environments do: MuJoCo clamps it for the forces of ctrllimited actuators, and the control
  /// cost is taken of the raw value (the paper's trainer sent unclipped samples).
  bool clamp_actions = true;
  /// Task files with a `randomisation` block: draw the randomised parameters every episode (the
  /// default). false: the nominal model and no noise or delay, e.g. for test environments.
  bool randomise = true;
  /// Randomised parameters held at a value every episode, by their EpisodeParameter name (e.g.
  /// "body_mass/pole" -> 1.5), with or without `randomise`: a sweep of one parameter. A name
  /// the task does not randomise is an error when the task is built (also for the C++ tasks,
  /// which randomise nothing).
  std::map<std::string, double> fixed_parameters;
};

/// `key = value` lines, one per option (zero_contact_forces, max_episode_steps, clamp_actions;
/// randomise only when false and fixed_parameters only when given, as `name:value` items
/// separated by spaces, so that the text of the defaults reads as before these two existed).
std::string to_text(const TaskOptions& options);
/// Parses to_text()'s output; an empty text gives the defaults, and a missing key keeps its
/// default. Throws std::invalid_argument naming an unknown key or a bad value.
TaskOptions parse_task_options(const std::string& text);

}  // namespace ppos::envs
