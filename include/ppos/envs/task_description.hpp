#pragma once

/// @file
/// A task described as data against the names of an MJCF model: observation terms, actuators,
/// reward terms, termination, reset noise, targets and domain randomisation. A task file
/// (ppos_taskfile) is parsed into one; DescribedTask executes it. Every item carries its
/// origin ("tasks/Reacher.yaml:14:7"), which the check against the model names in its errors.

#include <limits>
#include <string>
#include <vector>

namespace ppos::envs {

/// Where an item came from, for error messages: "FILE:LINE:COLUMN", or empty for a description
/// built in code.
using Origin = std::string;

/// What an observation term reads from mjData. Element names are the model's own; a position
/// element (kDifference, kHeight, kDistance) is a body (its frame origin, xpos) or a site, and
/// may be written "body:NAME" or "site:NAME" where a body and a site share the name.
enum class ObservationSource {
  kQpos,             ///< qpos entries of the joints `names` (empty: all), minus `exclude`
  kQvel,             ///< qvel entries (dofs) of the joints `names` (empty: all), minus `exclude`
  kSensor,           ///< sensordata of the sensors `names` (empty: all)
  kBodyPosition,     ///< xpos of the bodies `names`, 3 each
  kBodyOrientation,  ///< xquat of the bodies `names`, 4 each (w, x, y, z)
  kBodyVelocity,     ///< 6 per body: angular then linear velocity (mj_objectVelocity), world axes
  kSitePosition,     ///< site_xpos of the sites `names`, 3 each
  kDifference,       ///< position of names[0] minus position of names[1] (3 entries)
  kPreviousAction,   ///< the action of the step that led here (act_dim; zeros after a reset)
  kContactForces,    ///< cfrc_ext of the bodies `names` (empty: all, world included), 6 each
};

/// An element-wise function applied to an observation term (before clip and scale).
enum class ObservationTransform {
  kNone,
  kCos,  ///< cos of each entry (hinge angles)
  kSin,  ///< sin of each entry
};

/// One observation term: a block of consecutive observation entries.
struct ObservationTerm {
  ObservationSource source = ObservationSource::kQpos;
  std::vector<std::string> names;
  /// kQpos, kQvel: joints left out, or single entries "JOINT[i]" (i-th qpos/qvel entry of a
  /// multi-entry joint, e.g. "root[0]" for a free joint's x).
  std::vector<std::string> exclude;
  ObservationTransform transform = ObservationTransform::kNone;
  /// Each entry clamped into [clip_low, clip_high] (after the transform); infinite: no clip.
  double clip_low = -std::numeric_limits<double>::infinity();
  double clip_high = std::numeric_limits<double>::infinity();
  /// Factors after the clip: none (empty), one for every entry, or one per entry.
  std::vector<double> scale;
  Origin origin;
};

/// A scalar read from the simulation, for reward terms and termination ranges.
enum class QuantityKind {
  kAlive,            ///< 1 on every step (an alive bonus, with its weight)
  kJointPosition,    ///< qpos of the hinge or slide joint names[0]
  kJointVelocity,    ///< qvel of the hinge or slide joint names[0]
  kForwardVelocity,  ///< (p_after - p_before) / dt over the step: p the qpos of the slide joint
                     ///< names[0], or the position of the body or site names[0] along `axis`
  kHeight,           ///< z of the body or site names[0]
  kUpright,          ///< z component of the z axis of body names[0]: 1 upright, -1 upside down
  kDistance,         ///< |p(names[0]) - p(names[1])|, bodies or sites
  kControlSquared,   ///< sum of a_i^2 over the actuators `names` (empty: all), action as applied
                     ///< to the reward (clipped unless TaskOptions::clamp_actions is false)
  kContactForceSquared,  ///< sum over the bodies `names` (empty: all) of clip(cfrc_ext, +-clip)^2
};

/// A named scalar of the simulation state.
struct Quantity {
  QuantityKind kind = QuantityKind::kAlive;
  std::vector<std::string> names;
  int axis = 0;       ///< kForwardVelocity of a body or site: 0 x, 1 y, 2 z
  double clip = 1.0;  ///< kContactForceSquared: the bound of each force entry
  /// kControlSquared: accumulate with fused multiply-adds from the last entry to the first
  /// (a_0^2 + (a_1^2 + ...), one rounding per entry), the arithmetic GCC gave the C++ Reacher's
  /// -(a0*a0 + a1*a1). Default: each square rounded, summed from the first entry (the C++
  /// HalfCheetah). Sums are evaluated exactly as written (no contraction), see task_quantity.hpp.
  bool fused = false;
  Origin origin;
};

/// One named reward term: its amount is weight x quantity, signed (costs carry negative
/// weights), and the reward is the sum of the terms in order.
struct RewardTerm {
  std::string name;
  Quantity quantity;
  double weight = 1.0;
  /// Taken before the physics step, from the pre-step state and the step's action (Gym's
  /// Reacher); otherwise after it.
  bool before_step = false;
  Origin origin;
};

/// A healthy range: the episode terminates after a step that leaves quantity in [low, high]
/// (a NaN leaves every range).
struct TerminationRange {
  Quantity quantity;
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  Origin origin;
};

/// How a reset-noise or randomisation value is drawn.
enum class Distribution {
  kUniform,  ///< U(low, high)
  kNormal,   ///< std x N(0, 1), std = high (low unused)
};

/// Reset noise added to the qpos or qvel entries of `joints` (empty: every entry, in order).
struct ResetNoise {
  std::vector<std::string> joints;
  Distribution distribution = Distribution::kUniform;
  double low = 0, high = 0;
  Origin origin;
};

/// A target placed at every reset by the qpos of its slide joints: each coordinate drawn from
/// U(low, high), all redrawn until their Euclidean norm is below max_norm (Gym's Reacher); the
/// joints' velocities are zeroed after the qvel noise.
struct TargetSampling {
  std::vector<std::string> joints;
  double low = 0, high = 0;
  double max_norm = std::numeric_limits<double>::infinity();
  Origin origin;
};

/// What a domain-randomisation entry changes.
enum class RandomisedQuantity {
  kBodyMass,          ///< mass and inertia of bodies (one factor for both)
  kGeomFriction,      ///< the friction coefficients of geoms (all three)
  kJointDamping,      ///< dof_damping of the joints' dofs
  kJointArmature,     ///< dof_armature of the joints' dofs
  kActuatorGain,      ///< gainprm[0] and biasprm[1..2] of actuators (kp, kv scale together)
  kGravity,           ///< opt.gravity components named "x", "y", "z"
  kObservationNoise,  ///< std of a normal noise on every observation entry, every step
  kActionNoise,       ///< std of a normal noise on every control, every step
  kActionDelay,       ///< steps between an action and its effect: an integer in [low, high]
};

/// Whether a drawn value multiplies the nominal one or is added to it.
enum class Perturbation { kScale, kOffset };

/// One domain-randomisation entry, drawn at every reset from U(low, high) per element (or once
/// for all elements when `shared`). The noises and the delay have no elements and no
/// perturbation: the draw is the std or the step count itself.
struct Randomisation {
  RandomisedQuantity quantity = RandomisedQuantity::kBodyMass;
  std::vector<std::string> names;  ///< the elements (empty: all of the kind)
  Perturbation perturbation = Perturbation::kScale;
  double low = 1, high = 1;
  bool shared = false;
  Origin origin;
};

/// The names of the kinds, as task files spell them ("qpos", "forward_velocity", "body_mass",
/// ...) and as EpisodeParameter names begin.
std::string to_string(ObservationSource source);
std::string to_string(QuantityKind kind);
std::string to_string(RandomisedQuantity quantity);

/// A whole task against one MJCF model.
struct TaskDescription {
  std::string name;        ///< Task::name()
  std::string model_path;  ///< the MJCF file (absolute, or relative to the working directory)
  Origin origin;           ///< the description as a whole (its file)
  int frame_skip = 1;      ///< mj_step calls per env step
  int time_limit = 1000;   ///< steps before truncation (TaskOptions::max_episode_steps wins)
  std::vector<ObservationTerm> observation;
  /// The action's actuators: empty for all; otherwise every actuator of the model, in model
  /// order (the action is the model's ctrl vector).
  std::vector<std::string> actuators;
  Origin actuators_origin;
  std::vector<RewardTerm> reward;
  bool terminate_when_not_finite = false;  ///< terminate when a qpos or qvel entry is not finite
  std::vector<TerminationRange> healthy_ranges;
  std::vector<ResetNoise> qpos_noise;        ///< drawn first, in order
  std::vector<TargetSampling> targets;       ///< then the targets
  std::vector<ResetNoise> qvel_noise;        ///< then the qvel noise
  std::vector<Randomisation> randomisation;  ///< drawn before all of the above
};

}  // namespace ppos::envs
