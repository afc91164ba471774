#pragma once

/// @file
/// A TaskDescription checked against a compiled model and turned into index arrays: what a
/// DescribedTask executes at every step, with no name lookups and no allocations. Compiled
/// once per model and shared (read-only) by the instances of a pool.

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "ppos/envs/task_description.hpp"

namespace ppos::envs {

/// The compiled form of a TaskDescription (see compile_task_plan()).
struct TaskPlan {
  /// An mjData array (or the task's last action) that a term reads.
  enum class Field { kQpos, kQvel, kSensordata, kXpos, kXquat, kSiteXpos, kCfrcExt };

  /// A 3-vector in mjData: xpos of a body or site_xpos of a site, from entry `index` on.
  struct Point {
    Field field = Field::kXpos;
    int index = 0;
  };

  /// Writes `count` observation entries from `destination` on, then applies transform, clip and
  /// scale to them.
  struct ObservationOp {
    enum class Kind { kCopy, kDifference, kBodyVelocity, kPreviousAction } kind = Kind::kCopy;
    Field field = Field::kQpos;  ///< kCopy: the array, read from entry `source` on
    int source = 0;              ///< kCopy: first entry; kBodyVelocity: the body id
    Point a, b;                  ///< kDifference: a - b
    int count = 0;
    int destination = 0;
    ObservationTransform transform = ObservationTransform::kNone;
    bool clip = false;
    double clip_low = 0, clip_high = 0;
    bool scale = false;  ///< multiply by TaskPlan::observation_scale over the op's entries
  };

  /// A Quantity resolved to indices.
  struct QuantityOp {
    QuantityKind kind = QuantityKind::kAlive;
    int index = 0;  ///< kJointPosition: qpos address; kJointVelocity: dof address;
                    ///< kForwardVelocity of a joint: qpos address
    Point a, b;     ///< positions (kForwardVelocity of a body or site: `a`, component `axis`)
    int axis = 0;
    bool of_joint = false;      ///< kForwardVelocity: a joint's qpos (else a point)
    int before_slot = -1;       ///< kForwardVelocity: where before_step records p_before
    std::vector<int> elements;  ///< kControlSquared: action indices; kContactForceSquared: bodies
    double clip = 1.0;
    bool fused = false;  ///< kControlSquared: Quantity::fused
  };

  struct RewardOp {
    QuantityOp quantity;
    double weight = 1.0;
    bool before_step = false;
  };

  struct RangeOp {
    QuantityOp quantity;
    double low = 0, high = 0;
  };

  /// One reset-noise draw: entry `index` of qpos (or qvel) += the draw.
  struct NoiseOp {
    int index = 0;
    Distribution distribution = Distribution::kUniform;
    double low = 0, high = 0;
  };

  struct TargetOp {
    std::vector<int> qpos, dofs;
    double low = 0, high = 0, max_norm = 0;
  };

  /// One randomised parameter of the episode, drawn once per episode (or taken from
  /// TaskOptions::fixed_parameters): its name is parameter_names[index].
  struct ParameterDraw {
    RandomisedQuantity quantity = RandomisedQuantity::kBodyMass;
    double low = 0, high = 0;
    double neutral = 0;  ///< the value that changes nothing: 1 for a scale, else 0
  };

  /// Applies the value of parameter `parameter` to one model element: value x nominal (kScale)
  /// or nominal + value (kOffset), for each of the element's `count` nominal values.
  struct ModelEdit {
    RandomisedQuantity quantity = RandomisedQuantity::kBodyMass;
    Perturbation perturbation = Perturbation::kScale;
    int parameter = 0;
    int element = 0;  ///< body, geom, dof, actuator id, or gravity axis
    std::array<double, 4> nominal{};
  };

  std::string name;
  std::string model_path;
  int nq = 0, nv = 0, nu = 0, nbody = 0;
  int frame_skip = 1;
  int time_limit = 1000;
  int obs_dim = 0;
  bool uses_contact_forces = false;

  std::vector<ObservationOp> observation;
  std::vector<double> observation_scale;  ///< [obs_dim], 1 where no scale is given
  std::vector<std::string> reward_term_names;
  std::vector<RewardOp> reward;
  int before_slots = 0;  ///< forward velocities recorded before the step
  bool needs_previous_action = false;
  bool terminate_when_not_finite = false;
  std::vector<RangeOp> healthy_ranges;

  std::vector<NoiseOp> qpos_noise, qvel_noise;
  std::vector<TargetOp> targets;

  std::vector<std::string> parameter_names;  ///< EpisodeParameter names, in draw order
  std::vector<ParameterDraw> parameters;     ///< [parameter_names.size()]
  std::vector<ModelEdit> model_edits;        ///< the model parameters, in parameter order
  bool needs_set_const = false;  ///< masses or armatures change: mj_setConst after the edits
  int observation_noise = -1;    ///< parameter index of each, -1 when absent
  int action_noise = -1;
  int action_delay = -1;
  int max_action_delay = 0;
};

/// Checks `description` against `model` (loaded from `model_path`) and compiles it. Throws
/// std::invalid_argument naming the item's origin and what is wrong: an element the model lacks
/// (with the closest name of that kind), a joint of the wrong type, sizes that disagree
/// (scales, actuators), a bad range, a parameter randomised twice.
std::shared_ptr<const TaskPlan> compile_task_plan(const TaskDescription& description,
                                                  const mjModel* model,
                                                  const std::string& model_path);

}  // namespace ppos::envs
