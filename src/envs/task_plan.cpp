// compile_task_plan: every name of a TaskDescription looked up in the model once, every size
// checked, and the result laid out as index arrays for DescribedTask.

#include "ppos/envs/task_plan.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "ppos/core/closest_name.hpp"

namespace ppos::envs {
namespace {

using Plan = TaskPlan;

const char* kind_name(mjtObj type) {
  switch (type) {
    case mjOBJ_BODY:
      return "body";
    case mjOBJ_JOINT:
      return "joint";
    case mjOBJ_GEOM:
      return "geom";
    case mjOBJ_SITE:
      return "site";
    case mjOBJ_ACTUATOR:
      return "actuator";
    case mjOBJ_SENSOR:
      return "sensor";
    default:
      return "element";
  }
}

int count_of(const mjModel* m, mjtObj type) {
  switch (type) {
    case mjOBJ_BODY:
      return m->nbody;
    case mjOBJ_JOINT:
      return m->njnt;
    case mjOBJ_GEOM:
      return m->ngeom;
    case mjOBJ_SITE:
      return m->nsite;
    case mjOBJ_ACTUATOR:
      return m->nu;
    case mjOBJ_SENSOR:
      return m->nsensor;
    default:
      return 0;
  }
}

/// The name of element `id` of `type`, or "#id" for an unnamed one.
std::string element_name(const mjModel* m, mjtObj type, int id) {
  const char* name = mj_id2name(m, type, id);
  return name != nullptr && *name != '\0' ? std::string(name) : "#" + std::to_string(id);
}

std::vector<std::string> names_of(const mjModel* m, mjtObj type) {
  std::vector<std::string> names;
  for (int i = 0; i < count_of(m, type); ++i) {
    const char* name = mj_id2name(m, type, i);
    if (name != nullptr && *name != '\0') names.emplace_back(name);
  }
  return names;
}

int qpos_width(int joint_type) {
  return joint_type == mjJNT_FREE ? 7 : (joint_type == mjJNT_BALL ? 4 : 1);
}

int dof_width(int joint_type) {
  return joint_type == mjJNT_FREE ? 6 : (joint_type == mjJNT_BALL ? 3 : 1);
}

/// Looks names up in one model and words the errors.
class Resolver {
 public:
  Resolver(const TaskDescription& d, const mjModel* m, std::string model_path)
      : description_(d), m_(m), model_path_(std::move(model_path)) {}

  const mjModel* model() const { return m_; }

  [[noreturn]] void fail(const Origin& origin, const std::string& what) const {
    const std::string where =
        origin.empty() ? (description_.origin.empty() ? description_.name : description_.origin)
                       : origin;
    throw std::invalid_argument(where + ": " + what);
  }

  std::string model_text() const { return "model '" + model_path_ + "'"; }

  int id(mjtObj type, const std::string& name, const Origin& origin) const {
    const int id = mj_name2id(m_, type, name.c_str());
    if (id >= 0) return id;
    const std::vector<std::string> known = names_of(m_, type);
    std::string message =
        "no " + std::string(kind_name(type)) + " '" + name + "' in " + model_text();
    if (!known.empty()) message += " (closest: '" + core::closest_name(name, known) + "')";
    fail(origin, message);
  }

  /// Ids of `names`, or of every element of `type` when empty (bodies from 1: not the world,
  /// unless `with_world`).
  std::vector<int> ids(mjtObj type, const std::vector<std::string>& names, const Origin& origin,
                       bool with_world = false) const {
    std::vector<int> out;
    if (names.empty()) {
      const int first = type == mjOBJ_BODY && !with_world ? 1 : 0;
      for (int i = first; i < count_of(m_, type); ++i) out.push_back(i);
    } else {
      for (const std::string& n : names) out.push_back(id(type, n, origin));
    }
    return out;
  }

  /// A hinge or slide joint.
  int scalar_joint(const std::string& name, const Origin& origin) const {
    const int j = id(mjOBJ_JOINT, name, origin);
    const int type = m_->jnt_type[j];
    if (type != mjJNT_HINGE && type != mjJNT_SLIDE) {
      fail(origin, "joint '" + name + "' is a " + (type == mjJNT_FREE ? "free" : "ball") +
                       " joint; a hinge or slide joint is needed here");
    }
    return j;
  }

  /// A body's frame origin (xpos) or a site's position, by "body:NAME", "site:NAME" or a name
  /// that only one of the two kinds has.
  Plan::Point point(const std::string& reference, const Origin& origin) const {
    const auto prefixed = [&](const char* prefix) {
      const std::string p(prefix);
      return reference.compare(0, p.size(), p) == 0 ? reference.substr(p.size()) : std::string();
    };
    if (const std::string b = prefixed("body:"); !b.empty())
      return {Plan::Field::kXpos, 3 * id(mjOBJ_BODY, b, origin)};
    if (const std::string s = prefixed("site:"); !s.empty())
      return {Plan::Field::kSiteXpos, 3 * id(mjOBJ_SITE, s, origin)};
    const int body = mj_name2id(m_, mjOBJ_BODY, reference.c_str());
    const int site = mj_name2id(m_, mjOBJ_SITE, reference.c_str());
    if (body >= 0 && site >= 0) {
      fail(origin, "'" + reference + "' is both a body and a site of " + model_text() +
                       ": write body:" + reference + " or site:" + reference);
    }
    if (body >= 0) return {Plan::Field::kXpos, 3 * body};
    if (site >= 0) return {Plan::Field::kSiteXpos, 3 * site};
    std::vector<std::string> known = names_of(m_, mjOBJ_BODY);
    const std::vector<std::string> sites = names_of(m_, mjOBJ_SITE);
    known.insert(known.end(), sites.begin(), sites.end());
    fail(origin, "no body or site '" + reference + "' in " + model_text() + " (closest: '" +
                     core::closest_name(reference, known) + "')");
  }

 private:
  const TaskDescription& description_;
  const mjModel* m_;
  std::string model_path_;
};

/// The qpos (or qvel) entries of a term's joints minus its exclusions, in order.
std::vector<int> joint_entries(const Resolver& r, const ObservationTerm& term, bool positions) {
  const mjModel* m = r.model();
  const std::vector<int> joints = r.ids(mjOBJ_JOINT, term.names, term.origin);
  std::set<int> excluded;
  for (const std::string& e : term.exclude) {
    std::string joint = e;
    int entry = -1;
    const auto bracket = e.find('[');
    if (bracket != std::string::npos) {
      std::size_t used = 0;
      const std::string number = e.substr(bracket + 1, e.size() - bracket - 2);
      try {
        entry = std::stoi(number, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (e.back() != ']' || used != number.size() || number.empty() || entry < 0) {
        r.fail(term.origin, "exclude '" + e + "': expected JOINT or JOINT[i]");
      }
      joint = e.substr(0, bracket);
    }
    const int j = r.id(mjOBJ_JOINT, joint, term.origin);
    if (std::find(joints.begin(), joints.end(), j) == joints.end()) {
      r.fail(term.origin, "exclude '" + e + "': the term does not read joint '" + joint + "'");
    }
    const int width = positions ? qpos_width(m->jnt_type[j]) : dof_width(m->jnt_type[j]);
    const int first = positions ? m->jnt_qposadr[j] : m->jnt_dofadr[j];
    if (entry >= width) {
      r.fail(term.origin, "exclude '" + e + "': joint '" + joint + "' has " +
                              std::to_string(width) + (positions ? " qpos" : " qvel") + " entries");
    }
    for (int k = 0; k < width; ++k) {
      if (entry < 0 || entry == k) excluded.insert(first + k);
    }
  }
  std::vector<int> entries;
  for (int j : joints) {
    const int width = positions ? qpos_width(m->jnt_type[j]) : dof_width(m->jnt_type[j]);
    const int first = positions ? m->jnt_qposadr[j] : m->jnt_dofadr[j];
    for (int k = 0; k < width; ++k) {
      if (excluded.count(first + k) == 0) entries.push_back(first + k);
    }
  }
  return entries;
}

/// Copy ops of `field` for `entries`: one per run of consecutive indices.
void add_copies(Plan& plan, Plan::Field field, const std::vector<int>& entries,
                Plan::ObservationOp base) {
  std::size_t i = 0;
  while (i < entries.size()) {
    std::size_t j = i + 1;
    while (j < entries.size() && entries[j] == entries[j - 1] + 1) ++j;
    Plan::ObservationOp op = base;
    op.kind = Plan::ObservationOp::Kind::kCopy;
    op.field = field;
    op.source = entries[i];
    op.count = static_cast<int>(j - i);
    op.destination = plan.obs_dim;
    plan.obs_dim += op.count;
    plan.observation.push_back(op);
    i = j;
  }
}

void compile_observation(const Resolver& r, const ObservationTerm& term, Plan& plan) {
  const mjModel* m = r.model();
  const int first = plan.obs_dim;
  Plan::ObservationOp base;
  base.transform = term.transform;
  base.clip = std::isfinite(term.clip_low) || std::isfinite(term.clip_high);
  base.clip_low = term.clip_low;
  base.clip_high = term.clip_high;
  base.scale = !term.scale.empty();
  if (term.clip_low > term.clip_high) r.fail(term.origin, "clip: the low bound exceeds the high");
  const bool joints =
      term.source == ObservationSource::kQpos || term.source == ObservationSource::kQvel;
  if (!term.exclude.empty() && !joints) {
    r.fail(term.origin, "exclude applies to qpos and qvel terms only");
  }
  if (term.transform != ObservationTransform::kNone) {
    if (term.source != ObservationSource::kQpos) {
      r.fail(term.origin, "a cos or sin transform applies to hinge angles (qpos terms) only");
    }
    for (int j : r.ids(mjOBJ_JOINT, term.names, term.origin)) {
      if (m->jnt_type[j] != mjJNT_HINGE) {
        r.fail(term.origin, "a cos or sin transform needs hinge joints; '" +
                                element_name(m, mjOBJ_JOINT, j) + "' is not one");
      }
    }
  }
  const auto need_names = [&](std::size_t count) {
    if (term.names.size() != count) {
      r.fail(term.origin, to_string(term.source) + " takes " + std::to_string(count) +
                              " names, got " + std::to_string(term.names.size()));
    }
  };
  switch (term.source) {
    case ObservationSource::kQpos:
      add_copies(plan, Plan::Field::kQpos, joint_entries(r, term, true), base);
      break;
    case ObservationSource::kQvel:
      add_copies(plan, Plan::Field::kQvel, joint_entries(r, term, false), base);
      break;
    case ObservationSource::kSensor:
      for (int s : r.ids(mjOBJ_SENSOR, term.names, term.origin)) {
        std::vector<int> entries;
        for (int k = 0; k < m->sensor_dim[s]; ++k) entries.push_back(m->sensor_adr[s] + k);
        add_copies(plan, Plan::Field::kSensordata, entries, base);
      }
      break;
    case ObservationSource::kBodyPosition:
    case ObservationSource::kBodyOrientation:
    case ObservationSource::kContactForces: {
      const bool quat = term.source == ObservationSource::kBodyOrientation;
      const bool forces = term.source == ObservationSource::kContactForces;
      const int width = quat ? 4 : (forces ? 6 : 3);
      if (term.names.empty() && !forces) need_names(1);
      std::vector<int> entries;
      for (int b : r.ids(mjOBJ_BODY, term.names, term.origin, true)) {
        for (int k = 0; k < width; ++k) entries.push_back(width * b + k);
      }
      add_copies(plan,
                 quat ? Plan::Field::kXquat : (forces ? Plan::Field::kCfrcExt : Plan::Field::kXpos),
                 entries, base);
      if (forces) plan.uses_contact_forces = true;
      break;
    }
    case ObservationSource::kSitePosition: {
      if (term.names.empty()) need_names(1);
      std::vector<int> entries;
      for (int s : r.ids(mjOBJ_SITE, term.names, term.origin)) {
        for (int k = 0; k < 3; ++k) entries.push_back(3 * s + k);
      }
      add_copies(plan, Plan::Field::kSiteXpos, entries, base);
      break;
    }
    case ObservationSource::kBodyVelocity:
      if (term.names.empty()) need_names(1);
      for (int b : r.ids(mjOBJ_BODY, term.names, term.origin)) {
        Plan::ObservationOp op = base;
        op.kind = Plan::ObservationOp::Kind::kBodyVelocity;
        op.source = b;
        op.count = 6;
        op.destination = plan.obs_dim;
        plan.obs_dim += 6;
        plan.observation.push_back(op);
      }
      break;
    case ObservationSource::kDifference: {
      need_names(2);
      Plan::ObservationOp op = base;
      op.kind = Plan::ObservationOp::Kind::kDifference;
      op.a = r.point(term.names[0], term.origin);
      op.b = r.point(term.names[1], term.origin);
      op.count = 3;
      op.destination = plan.obs_dim;
      plan.obs_dim += 3;
      plan.observation.push_back(op);
      break;
    }
    case ObservationSource::kPreviousAction: {
      need_names(0);
      Plan::ObservationOp op = base;
      op.kind = Plan::ObservationOp::Kind::kPreviousAction;
      op.count = m->nu;
      op.destination = plan.obs_dim;
      plan.obs_dim += m->nu;
      plan.observation.push_back(op);
      plan.needs_previous_action = true;
      break;
    }
  }
  const int count = plan.obs_dim - first;
  if (count == 0) r.fail(term.origin, "the " + to_string(term.source) + " term reads no entries");
  plan.observation_scale.resize(static_cast<std::size_t>(plan.obs_dim), 1.0);
  if (!term.scale.empty()) {
    if (term.scale.size() != 1 && static_cast<int>(term.scale.size()) != count) {
      r.fail(term.origin, "scale has " + std::to_string(term.scale.size()) + " values; the " +
                              to_string(term.source) + " term has " + std::to_string(count) +
                              " entries (give 1 or " + std::to_string(count) + ")");
    }
    for (int k = 0; k < count; ++k) {
      plan.observation_scale[static_cast<std::size_t>(first + k)] =
          term.scale.size() == 1 ? term.scale[0] : term.scale[static_cast<std::size_t>(k)];
    }
  }
}

Plan::QuantityOp compile_quantity(const Resolver& r, const Quantity& q, Plan& plan) {
  const mjModel* m = r.model();
  Plan::QuantityOp op;
  op.kind = q.kind;
  if (q.fused && q.kind != QuantityKind::kControlSquared) {
    r.fail(q.origin, "fused applies to control_squared only");
  }
  const auto need_names = [&](std::size_t count) {
    if (q.names.size() != count) {
      r.fail(q.origin, to_string(q.kind) + " takes " + std::to_string(count) + " name" +
                           (count == 1 ? "" : "s") + ", got " + std::to_string(q.names.size()));
    }
  };
  switch (q.kind) {
    case QuantityKind::kAlive:
      need_names(0);
      break;
    case QuantityKind::kJointPosition:
      need_names(1);
      op.index = m->jnt_qposadr[r.scalar_joint(q.names[0], q.origin)];
      break;
    case QuantityKind::kJointVelocity:
      need_names(1);
      op.index = m->jnt_dofadr[r.scalar_joint(q.names[0], q.origin)];
      break;
    case QuantityKind::kForwardVelocity: {
      need_names(1);
      const std::string& n = q.names[0];
      const bool prefixed_joint = n.compare(0, 6, "joint:") == 0;
      const std::string joint = prefixed_joint ? n.substr(6) : n;
      const bool is_joint = mj_name2id(m, mjOBJ_JOINT, joint.c_str()) >= 0;
      const bool is_point = !prefixed_joint && (mj_name2id(m, mjOBJ_BODY, n.c_str()) >= 0 ||
                                                mj_name2id(m, mjOBJ_SITE, n.c_str()) >= 0);
      if (is_joint && is_point) {
        r.fail(q.origin, "'" + n + "' is a joint and a body or site of " + r.model_text() +
                             ": write joint:" + n + ", body:" + n + " or site:" + n);
      }
      if (prefixed_joint || (is_joint && !is_point)) {
        op.of_joint = true;
        op.index = m->jnt_qposadr[r.scalar_joint(joint, q.origin)];
      } else if (is_point || n.compare(0, 5, "body:") == 0 || n.compare(0, 5, "site:") == 0) {
        op.a = r.point(n, q.origin);
      } else {
        std::vector<std::string> known = names_of(m, mjOBJ_JOINT);
        for (mjtObj t : {mjOBJ_BODY, mjOBJ_SITE}) {
          const std::vector<std::string> more = names_of(m, t);
          known.insert(known.end(), more.begin(), more.end());
        }
        r.fail(q.origin, "no joint, body or site '" + n + "' in " + r.model_text() +
                             " (closest: '" + core::closest_name(n, known) + "')");
      }
      if (q.axis < 0 || q.axis > 2) r.fail(q.origin, "axis must be x, y or z");
      op.axis = q.axis;
      op.before_slot = plan.before_slots++;
      break;
    }
    case QuantityKind::kHeight:
      need_names(1);
      op.a = r.point(q.names[0], q.origin);
      break;
    case QuantityKind::kUpright:
      need_names(1);
      op.index = 9 * r.id(mjOBJ_BODY, q.names[0], q.origin) + 8;  // xmat[2][2]
      break;
    case QuantityKind::kDistance:
      need_names(2);
      op.a = r.point(q.names[0], q.origin);
      op.b = r.point(q.names[1], q.origin);
      break;
    case QuantityKind::kControlSquared:
      op.elements = r.ids(mjOBJ_ACTUATOR, q.names, q.origin);
      op.fused = q.fused;
      break;
    case QuantityKind::kContactForceSquared:
      op.elements = r.ids(mjOBJ_BODY, q.names, q.origin, true);
      if (!(q.clip > 0)) r.fail(q.origin, "the contact force clip must be > 0");
      op.clip = q.clip;
      plan.uses_contact_forces = true;
      break;
  }
  return op;
}

void compile_noise(const Resolver& r, const std::vector<ResetNoise>& noises, bool positions,
                   std::vector<Plan::NoiseOp>& out) {
  const mjModel* m = r.model();
  for (const ResetNoise& n : noises) {
    if (n.distribution == Distribution::kUniform ? !(n.low <= n.high) : !(n.high >= 0)) {
      r.fail(n.origin, n.distribution == Distribution::kUniform
                           ? "uniform noise: low must not exceed high"
                           : "normal noise: std must be >= 0");
    }
    for (int j : r.ids(mjOBJ_JOINT, n.joints, n.origin)) {
      const int width = positions ? qpos_width(m->jnt_type[j]) : dof_width(m->jnt_type[j]);
      const int first = positions ? m->jnt_qposadr[j] : m->jnt_dofadr[j];
      for (int k = 0; k < width; ++k) out.push_back({first + k, n.distribution, n.low, n.high});
    }
  }
}

void compile_target(const Resolver& r, const TargetSampling& t, Plan& plan) {
  const mjModel* m = r.model();
  if (t.joints.empty()) r.fail(t.origin, "a target needs its joints");
  if (!(t.low < t.high)) r.fail(t.origin, "target: low must be below high");
  if (!(t.max_norm > 0)) r.fail(t.origin, "target: max_norm must be > 0");
  Plan::TargetOp op;
  op.low = t.low;
  op.high = t.high;
  op.max_norm = t.max_norm;
  double nearest_sq = 0;  // the point of the box nearest the origin must be inside the disc
  for (const std::string& name : t.joints) {
    const int j = r.scalar_joint(name, t.origin);
    op.qpos.push_back(m->jnt_qposadr[j]);
    op.dofs.push_back(m->jnt_dofadr[j]);
    const double nearest = std::clamp(0.0, t.low, t.high);
    nearest_sq += nearest * nearest;
  }
  if (!(std::sqrt(nearest_sq) < t.max_norm)) {
    r.fail(t.origin, "target: no point of the box [low, high] lies within max_norm");
  }
  plan.targets.push_back(std::move(op));
}

void compile_randomisation(const Resolver& r, const Randomisation& e, Plan& plan) {
  const mjModel* m = r.model();
  const std::string kind = to_string(e.quantity);
  if (!(e.low <= e.high)) r.fail(e.origin, kind + ": low must not exceed high");
  const auto add_parameter = [&](const std::string& element) {
    const std::string name = kind + "/" + element;
    if (std::find(plan.parameter_names.begin(), plan.parameter_names.end(), name) !=
        plan.parameter_names.end()) {
      r.fail(e.origin, "'" + name + "' is randomised twice");
    }
    plan.parameter_names.push_back(name);
    const bool scale = e.perturbation == Perturbation::kScale &&
                       e.quantity != RandomisedQuantity::kObservationNoise &&
                       e.quantity != RandomisedQuantity::kActionNoise &&
                       e.quantity != RandomisedQuantity::kActionDelay;
    plan.parameters.push_back({e.quantity, e.low, e.high, scale ? 1.0 : 0.0});
    return static_cast<int>(plan.parameter_names.size()) - 1;
  };
  switch (e.quantity) {
    case RandomisedQuantity::kObservationNoise:
    case RandomisedQuantity::kActionNoise:
    case RandomisedQuantity::kActionDelay: {
      if (!e.names.empty()) r.fail(e.origin, kind + " takes no element names");
      if (!(e.low >= 0)) r.fail(e.origin, kind + ": the range must be >= 0");
      const bool delay = e.quantity == RandomisedQuantity::kActionDelay;
      if (delay && (e.low != std::floor(e.low) || e.high != std::floor(e.high) || e.high > 1000)) {
        r.fail(e.origin, "action_delay: the range must be whole steps in [0, 1000]");
      }
      const int p = add_parameter(delay ? "steps" : "std");
      if (e.quantity == RandomisedQuantity::kObservationNoise) plan.observation_noise = p;
      if (e.quantity == RandomisedQuantity::kActionNoise) plan.action_noise = p;
      if (delay) {
        plan.action_delay = p;
        plan.max_action_delay = static_cast<int>(e.high);
      }
      return;
    }
    default:
      break;
  }
  if (e.perturbation == Perturbation::kScale && !(e.low >= 0)) {
    r.fail(e.origin, kind + ": a scale must be >= 0");
  }
  if (e.quantity == RandomisedQuantity::kBodyMass && e.perturbation == Perturbation::kScale &&
      !(e.low > 0)) {
    r.fail(e.origin, "body_mass: a scale must be > 0");
  }
  // The elements: (parameter name suffix, [(element id, nominal values)]).
  struct Element {
    std::string name;
    std::vector<std::pair<int, std::array<double, 4>>> edits;
  };
  std::vector<Element> elements;
  switch (e.quantity) {
    case RandomisedQuantity::kBodyMass:
      for (int b : r.ids(mjOBJ_BODY, e.names, e.origin)) {
        elements.push_back({element_name(m, mjOBJ_BODY, b),
                            {{b,
                              {m->body_mass[b], m->body_inertia[3 * b], m->body_inertia[3 * b + 1],
                               m->body_inertia[3 * b + 2]}}}});
      }
      if (e.perturbation == Perturbation::kOffset) {
        for (const Element& el : elements) {
          if (!(el.edits[0].second[0] + e.low > 0)) {
            r.fail(e.origin, "body_mass: an offset of " + std::to_string(e.low) + " leaves body '" +
                                 el.name + "' without mass");
          }
        }
      }
      plan.needs_set_const = true;
      break;
    case RandomisedQuantity::kGeomFriction:
      for (int g : r.ids(mjOBJ_GEOM, e.names, e.origin)) {
        elements.push_back({element_name(m, mjOBJ_GEOM, g),
                            {{g,
                              {m->geom_friction[3 * g], m->geom_friction[3 * g + 1],
                               m->geom_friction[3 * g + 2], 0}}}});
      }
      break;
    case RandomisedQuantity::kJointDamping:
    case RandomisedQuantity::kJointArmature:
      for (int j : r.ids(mjOBJ_JOINT, e.names, e.origin)) {
        Element el{element_name(m, mjOBJ_JOINT, j), {}};
        for (int k = 0; k < dof_width(m->jnt_type[j]); ++k) {
          const int dof = m->jnt_dofadr[j] + k;
          const double nominal = e.quantity == RandomisedQuantity::kJointDamping
                                     ? m->dof_damping[dof]
                                     : m->dof_armature[dof];
          el.edits.push_back({dof, {nominal, 0, 0, 0}});
        }
        elements.push_back(std::move(el));
      }
      if (e.quantity == RandomisedQuantity::kJointArmature) plan.needs_set_const = true;
      break;
    case RandomisedQuantity::kActuatorGain:
      if (e.perturbation != Perturbation::kScale) {
        r.fail(e.origin, "actuator_gain takes a scale (the gain and its bias terms together)");
      }
      for (int a : r.ids(mjOBJ_ACTUATOR, e.names, e.origin)) {
        elements.push_back(
            {element_name(m, mjOBJ_ACTUATOR, a),
             {{a,
               {m->actuator_gainprm[mjNGAIN * a], m->actuator_biasprm[mjNBIAS * a + 1],
                m->actuator_biasprm[mjNBIAS * a + 2], 0}}}});
      }
      break;
    case RandomisedQuantity::kGravity: {
      const std::vector<std::string> axes =
          e.names.empty() ? std::vector<std::string>{"x", "y", "z"} : e.names;
      for (const std::string& axis : axes) {
        if (axis != "x" && axis != "y" && axis != "z") {
          r.fail(e.origin, "gravity: no axis '" + axis + "' (x, y or z)");
        }
        const int k = axis[0] - 'x';
        elements.push_back({axis, {{k, {m->opt.gravity[k], 0, 0, 0}}}});
      }
      break;
    }
    default:
      break;
  }
  if (elements.empty()) r.fail(e.origin, kind + ": no element to randomise");
  int shared_parameter = -1;
  if (e.shared) {
    std::string joined;
    for (const Element& el : elements) joined += (joined.empty() ? "" : "+") + el.name;
    shared_parameter = add_parameter(e.names.empty() ? "all" : joined);
  }
  for (const Element& el : elements) {
    const int p = e.shared ? shared_parameter : add_parameter(el.name);
    for (const auto& [id, nominal] : el.edits) {
      plan.model_edits.push_back({e.quantity, e.perturbation, p, id, nominal});
    }
  }
}

}  // namespace

std::shared_ptr<const TaskPlan> compile_task_plan(const TaskDescription& d, const mjModel* m,
                                                  const std::string& model_path) {
  if (m == nullptr) throw std::invalid_argument(d.name + ": no model given");
  const Resolver r(d, m, model_path);
  auto plan = std::make_shared<TaskPlan>();
  plan->name = d.name;
  plan->model_path = model_path;
  plan->nq = m->nq;
  plan->nv = m->nv;
  plan->nu = m->nu;
  plan->nbody = m->nbody;
  if (d.name.empty()) r.fail(d.origin, "the task has no name");
  if (d.frame_skip < 1) r.fail(d.origin, "frame_skip must be >= 1");
  if (d.time_limit < 1) r.fail(d.origin, "time_limit must be >= 1");
  plan->frame_skip = d.frame_skip;
  plan->time_limit = d.time_limit;

  if (d.observation.empty()) r.fail(d.origin, "the observation has no terms");
  for (const ObservationTerm& term : d.observation) compile_observation(r, term, *plan);

  if (m->nu == 0) r.fail(d.origin, "model '" + model_path + "' has no actuators");
  if (!d.actuators.empty()) {
    for (std::size_t i = 0; i < d.actuators.size(); ++i) {
      const int a = r.id(mjOBJ_ACTUATOR, d.actuators[i], d.actuators_origin);
      if (a != static_cast<int>(i)) {
        r.fail(d.actuators_origin,
               "action entry " + std::to_string(i) + " is actuator '" + d.actuators[i] +
                   "', the model's actuator " + std::to_string(i) + " is '" +
                   element_name(m, mjOBJ_ACTUATOR, static_cast<int>(i)) +
                   "' (the action is the model's ctrl vector: every actuator, in model order)");
      }
    }
    if (static_cast<int>(d.actuators.size()) != m->nu) {
      r.fail(d.actuators_origin, "the action names " + std::to_string(d.actuators.size()) +
                                     " actuators, the model has " + std::to_string(m->nu) +
                                     " (the action is every actuator, in model order)");
    }
  }

  if (d.reward.empty()) r.fail(d.origin, "the reward has no terms");
  for (const RewardTerm& t : d.reward) {
    if (t.name.empty()) r.fail(t.origin, "a reward term needs a name");
    if (std::find(plan->reward_term_names.begin(), plan->reward_term_names.end(), t.name) !=
        plan->reward_term_names.end()) {
      r.fail(t.origin, "reward term '" + t.name + "' is given twice");
    }
    if (!std::isfinite(t.weight)) r.fail(t.origin, "the weight must be finite");
    plan->reward_term_names.push_back(t.name);
    plan->reward.push_back({compile_quantity(r, t.quantity, *plan), t.weight, t.before_step});
  }

  plan->terminate_when_not_finite = d.terminate_when_not_finite;
  for (const TerminationRange& range : d.healthy_ranges) {
    if (!(range.low <= range.high)) r.fail(range.origin, "range: low must not exceed high");
    plan->healthy_ranges.push_back(
        {compile_quantity(r, range.quantity, *plan), range.low, range.high});
  }

  compile_noise(r, d.qpos_noise, true, plan->qpos_noise);
  compile_noise(r, d.qvel_noise, false, plan->qvel_noise);
  for (const TargetSampling& t : d.targets) compile_target(r, t, *plan);
  for (const Randomisation& e : d.randomisation) compile_randomisation(r, e, *plan);
  return plan;
}

}  // namespace ppos::envs
