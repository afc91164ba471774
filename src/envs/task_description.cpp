// The names of the task description's kinds: one spelling for task files, messages and the
// randomised parameters' names.

#include "ppos/envs/task_description.hpp"

namespace ppos::envs {

std::string to_string(ObservationSource source) {
  switch (source) {
    case ObservationSource::kQpos:
      return "qpos";
    case ObservationSource::kQvel:
      return "qvel";
    case ObservationSource::kSensor:
      return "sensor";
    case ObservationSource::kBodyPosition:
      return "body_position";
    case ObservationSource::kBodyOrientation:
      return "body_orientation";
    case ObservationSource::kBodyVelocity:
      return "body_velocity";
    case ObservationSource::kSitePosition:
      return "site_position";
    case ObservationSource::kDifference:
      return "difference";
    case ObservationSource::kPreviousAction:
      return "previous_action";
    case ObservationSource::kContactForces:
      return "contact_forces";
  }
  return "?";
}

std::string to_string(QuantityKind kind) {
  switch (kind) {
    case QuantityKind::kAlive:
      return "alive";
    case QuantityKind::kJointPosition:
      return "joint_position";
    case QuantityKind::kJointVelocity:
      return "joint_velocity";
    case QuantityKind::kForwardVelocity:
      return "forward_velocity";
    case QuantityKind::kHeight:
      return "height";
    case QuantityKind::kUpright:
      return "upright";
    case QuantityKind::kDistance:
      return "distance";
    case QuantityKind::kControlSquared:
      return "control_squared";
    case QuantityKind::kContactForceSquared:
      return "contact_force_squared";
  }
  return "?";
}

std::string to_string(RandomisedQuantity quantity) {
  switch (quantity) {
    case RandomisedQuantity::kBodyMass:
      return "body_mass";
    case RandomisedQuantity::kGeomFriction:
      return "geom_friction";
    case RandomisedQuantity::kJointDamping:
      return "joint_damping";
    case RandomisedQuantity::kJointArmature:
      return "joint_armature";
    case RandomisedQuantity::kActuatorGain:
      return "actuator_gain";
    case RandomisedQuantity::kGravity:
      return "gravity";
    case RandomisedQuantity::kObservationNoise:
      return "observation_noise";
    case RandomisedQuantity::kActionNoise:
      return "action_noise";
    case RandomisedQuantity::kActionDelay:
      return "action_delay";
  }
  return "?";
}

}  // namespace ppos::envs
