// DescribedTask: a TaskPlan executed step by step, with its domain randomisation.

#include "ppos/envs/described_task.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "ppos/core/closest_name.hpp"
#include "ppos/envs/task_quantity.hpp"

namespace ppos::envs {

namespace {

TaskSpec spec_of(const TaskPlan& plan) {
  TaskSpec s;
  s.name = plan.name;
  s.nq = plan.nq;
  s.nv = plan.nv;
  s.nu = plan.nu;
  s.nbody = plan.nbody;
  s.obs_dim = plan.obs_dim;
  s.frame_skip = plan.frame_skip;
  s.max_episode_steps = plan.time_limit;
  s.reward_term_names = plan.reward_term_names;
  s.uses_contact_forces = plan.uses_contact_forces;
  s.randomised = !plan.parameter_names.empty();
  return s;
}

/// Whether the episode parameter `p` edits the model (rather than being a noise or the delay).
bool edits_model(const TaskPlan& plan, int p) {
  return p != plan.observation_noise && p != plan.action_noise && p != plan.action_delay;
}

/// Parameter indices of `options.fixed_parameters`; throws naming an unknown one.
std::vector<int> fixed_indices(const TaskPlan& plan, const TaskOptions& options) {
  std::vector<int> out;
  for (const auto& [name, value] : options.fixed_parameters) {
    const auto it = std::find(plan.parameter_names.begin(), plan.parameter_names.end(), name);
    if (it == plan.parameter_names.end()) {
      throw std::invalid_argument(
          plan.name + ": fixed parameter '" + name + "' is not randomised by the task" +
          (plan.parameter_names.empty()
               ? std::string(" (it randomises nothing)")
               : " (closest: '" + core::closest_name(name, plan.parameter_names) + "')"));
    }
    out.push_back(static_cast<int>(it - plan.parameter_names.begin()));
  }
  return out;
}

const double* field_of(const mjData* d, TaskPlan::Field field) {
  switch (field) {
    case TaskPlan::Field::kQpos:
      return d->qpos;
    case TaskPlan::Field::kQvel:
      return d->qvel;
    case TaskPlan::Field::kSensordata:
      return d->sensordata;
    case TaskPlan::Field::kXpos:
      return d->xpos;
    case TaskPlan::Field::kXquat:
      return d->xquat;
    case TaskPlan::Field::kSiteXpos:
      return d->site_xpos;
    case TaskPlan::Field::kCfrcExt:
      return d->cfrc_ext;
  }
  return d->qpos;
}

}  // namespace

namespace detail {

DescribedTaskModel::DescribedTaskModel(const TaskPlan& plan, const LoadedModel& shared,
                                       const TaskOptions& options)
    : simulated(shared) {
  if (shared.model == nullptr) throw std::invalid_argument(plan.name + ": no model given");
  bool edits = false;
  if (options.randomise) {
    for (std::size_t p = 0; p < plan.parameters.size(); ++p)
      edits = edits || edits_model(plan, static_cast<int>(p));
  }
  for (int p : fixed_indices(plan, options)) edits = edits || edits_model(plan, p);
  if (!edits) return;
  mjModel* copy = mj_copyModel(nullptr, shared.model.get());
  if (copy == nullptr) {
    throw std::runtime_error(plan.name + ": mj_copyModel failed for model '" + shared.path + "'");
  }
  own.reset(copy, [](mjModel* m) { mj_deleteModel(m); });
  simulated = LoadedModel{own, shared.path};
}

}  // namespace detail

DescribedTask::DescribedTask(std::shared_ptr<const TaskPlan> plan, const LoadedModel& model,
                             const TaskOptions& options)
    : detail::DescribedTaskModel(*plan, model, options),
      Task(spec_of(*plan), simulated, options),
      plan_(std::move(plan)) {
  const std::size_t np = plan_->parameter_names.size();
  parameters_.resize(np);
  fixed_.assign(np, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t p = 0; p < np; ++p) {
    parameters_[p] = {plan_->parameter_names[p], plan_->parameters[p].neutral};
  }
  for (int p : fixed_indices(*plan_, options)) {
    fixed_[static_cast<std::size_t>(p)] = options.fixed_parameters.at(plan_->parameter_names[p]);
  }
  randomise_ = np > 0 && (options.randomise || !options.fixed_parameters.empty());
  before_.assign(static_cast<std::size_t>(plan_->before_slots), 0.0);
  action_.assign(static_cast<std::size_t>(plan_->nu), 0.0);
  previous_action_.assign(static_cast<std::size_t>(plan_->nu), 0.0);
  delay_line_.assign(static_cast<std::size_t>(plan_->max_action_delay * plan_->nu), 0.0);
}

void DescribedTask::draw_parameters(TaskRng& rng) {
  for (std::size_t p = 0; p < parameters_.size(); ++p) {
    const TaskPlan::ParameterDraw& draw = plan_->parameters[p];
    double value = draw.neutral;
    if (!std::isnan(fixed_[p])) {
      value = fixed_[p];
    } else if (options().randomise) {
      if (draw.quantity == RandomisedQuantity::kActionDelay) {
        const double steps = draw.low + std::floor(rng.uniform01() * (draw.high - draw.low + 1));
        value = std::min(steps, draw.high);
      } else {
        value = rng.uniform(draw.low, draw.high);
      }
    }
    parameters_[p].value = value;
  }
  const auto value_of = [&](int p) {
    return p < 0 ? 0.0 : parameters_[static_cast<std::size_t>(p)].value;
  };
  observation_noise_ = value_of(plan_->observation_noise);
  action_noise_ = value_of(plan_->action_noise);
  delay_ = std::clamp(static_cast<int>(value_of(plan_->action_delay)), 0, plan_->max_action_delay);
  if (observation_noise_ > 0) observation_key_ = rng.word();
  if (action_noise_ > 0) action_key_ = rng.word();
}

void DescribedTask::apply_model_edits() {
  mjModel* m = own.get();
  for (const TaskPlan::ModelEdit& e : plan_->model_edits) {
    const double v = parameters_[static_cast<std::size_t>(e.parameter)].value;
    const bool scale = e.perturbation == Perturbation::kScale;
    const auto changed = [&](double nominal) { return scale ? v * nominal : nominal + v; };
    const auto& n = e.nominal;
    switch (e.quantity) {
      case RandomisedQuantity::kBodyMass: {
        const double mass = changed(n[0]);
        const double factor = scale ? v : (n[0] > 0 ? mass / n[0] : 1.0);  // inertia follows
        m->body_mass[e.element] = mass;
        for (int k = 0; k < 3; ++k) m->body_inertia[3 * e.element + k] = factor * n[1 + k];
        break;
      }
      case RandomisedQuantity::kGeomFriction:
        for (int k = 0; k < 3; ++k) m->geom_friction[3 * e.element + k] = changed(n[k]);
        break;
      case RandomisedQuantity::kJointDamping:
        m->dof_damping[e.element] = changed(n[0]);
        break;
      case RandomisedQuantity::kJointArmature:
        m->dof_armature[e.element] = changed(n[0]);
        break;
      case RandomisedQuantity::kActuatorGain:
        m->actuator_gainprm[mjNGAIN * e.element] = v * n[0];
        m->actuator_biasprm[mjNBIAS * e.element + 1] = v * n[1];
        m->actuator_biasprm[mjNBIAS * e.element + 2] = v * n[2];
        break;
      case RandomisedQuantity::kGravity:
        m->opt.gravity[e.element] = changed(n[0]);
        break;
      default:
        break;
    }
  }
}

void DescribedTask::reset_model(TaskRng& rng, double* qpos, double* qvel) {
  const TaskPlan& plan = *plan_;
  if (randomise_) {
    draw_parameters(rng);
    if (own != nullptr) {
      apply_model_edits();
      if (plan.needs_set_const) {
        // mj_setConst recomputes what the masses and armatures determine (subtree masses,
        // inverse weights of the constraint solver, ...) and uses mjData as scratch.
        mj_setConst(own.get(), mutable_data());
        mj_resetData(own.get(), mutable_data());  // qpos and qvel stay the same arrays
      }
    }
  }
  for (const TaskPlan::NoiseOp& n : plan.qpos_noise) {
    qpos[n.index] += n.distribution == Distribution::kUniform ? rng.uniform(n.low, n.high)
                                                              : n.high * rng.normal();
  }
  for (const TaskPlan::TargetOp& t : plan.targets) {
    double norm_sq = 0;
    do {
      norm_sq = 0;
      for (int q : t.qpos) {
        qpos[q] = rng.uniform(t.low, t.high);
        norm_sq += qpos[q] * qpos[q];
      }
    } while (!(std::sqrt(norm_sq) < t.max_norm));
  }
  for (const TaskPlan::NoiseOp& n : plan.qvel_noise) {
    qvel[n.index] += n.distribution == Distribution::kUniform ? rng.uniform(n.low, n.high)
                                                              : n.high * rng.normal();
  }
  for (const TaskPlan::TargetOp& t : plan.targets) {
    for (int v : t.dofs) qvel[v] = 0;
  }
  std::fill(previous_action_.begin(), previous_action_.end(), 0.0);
  std::fill(delay_line_.begin(), delay_line_.end(), 0.0);
  delay_head_ = 0;
}

double DescribedTask::quantity(const TaskPlan::QuantityOp& q, const double* action) const {
  return evaluate_quantity(q, data(), action, before_.data(), dt());
}

void DescribedTask::before_step(const double* ctrl, double* terms) {
  const TaskPlan& plan = *plan_;
  const double* action = ctrl;
  if (delay_ > 0 || action_noise_ > 0) {
    // The agent's action is kept for the costs; ctrl gets the delayed, noisy one.
    const int nu = plan.nu;
    std::copy(ctrl, ctrl + nu, action_.begin());
    action = action_.data();
    double* applied = mutable_data()->ctrl;
    if (delay_ > 0) {
      double* slot = delay_line_.data() + static_cast<std::ptrdiff_t>(delay_head_) * nu;
      std::copy(slot, slot + nu, applied);
      std::copy(action, action + nu, slot);
      delay_head_ = (delay_head_ + 1) % delay_;
    }
    if (action_noise_ > 0) {
      const std::uint64_t first = static_cast<std::uint64_t>(elapsed_steps()) * nu;
      for (int i = 0; i < nu; ++i) {
        double a = applied[i] + action_noise_ * counter_normal(action_key_, first + i);
        if (options().clamp_actions) a = std::clamp(a, action_low()[i], action_high()[i]);
        applied[i] = a;
      }
    }
  }
  if (plan.needs_previous_action) {
    std::copy(action, action + plan.nu, previous_action_.begin());
  }
  const mjData* d = data();
  const auto record = [&](const TaskPlan::QuantityOp& q) {
    if (q.kind != QuantityKind::kForwardVelocity) return;
    before_[static_cast<std::size_t>(q.before_slot)] =
        q.of_joint ? d->qpos[q.index] : point_of(d, q.a)[q.axis];
  };
  for (const TaskPlan::RewardOp& r : plan.reward) record(r.quantity);
  for (const TaskPlan::RangeOp& r : plan.healthy_ranges) record(r.quantity);
  for (std::size_t i = 0; i < plan.reward.size(); ++i) {
    const TaskPlan::RewardOp& r = plan.reward[i];
    if (r.before_step) terms[i] = r.weight * quantity(r.quantity, action);
  }
}

bool DescribedTask::after_step(const double* ctrl, double* terms) {
  const TaskPlan& plan = *plan_;
  const double* action = delay_ > 0 || action_noise_ > 0 ? action_.data() : ctrl;
  for (std::size_t i = 0; i < plan.reward.size(); ++i) {
    const TaskPlan::RewardOp& r = plan.reward[i];
    if (!r.before_step) terms[i] = r.weight * quantity(r.quantity, action);
  }
  const mjData* d = data();
  if (plan.terminate_when_not_finite) {
    for (int i = 0; i < plan.nq; ++i) {
      if (!std::isfinite(d->qpos[i])) return true;
    }
    for (int i = 0; i < plan.nv; ++i) {
      if (!std::isfinite(d->qvel[i])) return true;
    }
  }
  for (const TaskPlan::RangeOp& r : plan.healthy_ranges) {
    const double v = quantity(r.quantity, action);
    if (!(r.low <= v && v <= r.high)) return true;
  }
  return false;
}

void DescribedTask::observe(double* obs) const {
  const TaskPlan& plan = *plan_;
  const mjData* d = data();
  using Kind = TaskPlan::ObservationOp::Kind;
  for (const TaskPlan::ObservationOp& op : plan.observation) {
    double* out = obs + op.destination;
    switch (op.kind) {
      case Kind::kCopy: {
        const double* source = field_of(d, op.field) + op.source;
        for (int k = 0; k < op.count; ++k) out[k] = source[k];
        break;
      }
      case Kind::kDifference: {
        const double* a = point_of(d, op.a);
        const double* b = point_of(d, op.b);
        for (int k = 0; k < 3; ++k) out[k] = a[k] - b[k];
        break;
      }
      case Kind::kBodyVelocity:
        mj_objectVelocity(model(), d, mjOBJ_BODY, op.source, out, 0);
        break;
      case Kind::kPreviousAction:
        std::copy(previous_action_.begin(), previous_action_.end(), out);
        break;
    }
    if (op.transform == ObservationTransform::kCos) {
      for (int k = 0; k < op.count; ++k) out[k] = std::cos(out[k]);
    } else if (op.transform == ObservationTransform::kSin) {
      for (int k = 0; k < op.count; ++k) out[k] = std::sin(out[k]);
    }
    if (op.clip) {
      for (int k = 0; k < op.count; ++k) out[k] = std::clamp(out[k], op.clip_low, op.clip_high);
    }
    if (op.scale) {
      const double* factor = plan.observation_scale.data() + op.destination;
      for (int k = 0; k < op.count; ++k) out[k] *= factor[k];
    }
  }
  if (observation_noise_ > 0) {
    const std::uint64_t first = static_cast<std::uint64_t>(elapsed_steps()) * plan.obs_dim;
    for (int i = 0; i < plan.obs_dim; ++i) {
      obs[i] += observation_noise_ * counter_normal(observation_key_, first + i);
    }
  }
}

void DescribedTask::set_previous_action(const double* action) {
  if (action == nullptr) {
    std::fill(previous_action_.begin(), previous_action_.end(), 0.0);
  } else {
    std::copy(action, action + plan_->nu, previous_action_.begin());
  }
}

std::unique_ptr<Task> make_described_task(const TaskDescription& description,
                                          const LoadedModel& model, const TaskOptions& options) {
  return std::make_unique<DescribedTask>(
      compile_task_plan(description, model.model.get(), model.path), model, options);
}

}  // namespace ppos::envs
