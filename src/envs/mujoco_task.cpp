// The Task base class: validation, clipping, substepping and bookkeeping common to all tasks.

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "ppos/envs/task.hpp"

namespace ppos::envs {

Task::Task(TaskSpec spec, LoadedModel model, const TaskOptions& options)
    : spec_(std::move(spec)), model_(std::move(model)), options_(options) {
  const mjModel* m = model_.model.get();
  if (m == nullptr) {
    throw std::invalid_argument(spec_.name + ": no model given (model path '" + model_.path + "')");
  }
  std::ostringstream mismatch;
  auto check = [&](const char* what, int got, int expected) {
    if (got != expected) mismatch << " " << what << "=" << got << " (expected " << expected << ")";
  };
  check("nq", m->nq, spec_.nq);
  check("nv", m->nv, spec_.nv);
  check("nu", m->nu, spec_.nu);
  if (spec_.nbody > 0) check("nbody", m->nbody, spec_.nbody);
  if (!mismatch.str().empty()) {
    throw std::runtime_error(spec_.name + ": model '" + model_.path +
                             "' does not match the task:" + mismatch.str());
  }
  if (!options_.fixed_parameters.empty() && !spec_.randomised) {
    throw std::invalid_argument(spec_.name + ": fixed_parameters given ('" +
                                options_.fixed_parameters.begin()->first +
                                "', ...), but the task randomises nothing");
  }
  if (options_.max_episode_steps < 0) {
    throw std::invalid_argument(spec_.name + ": max_episode_steps is " +
                                std::to_string(options_.max_episode_steps) + ", expected >= 0");
  }
  max_episode_steps_ =
      options_.max_episode_steps > 0 ? options_.max_episode_steps : spec_.max_episode_steps;
  dt_ = m->opt.timestep * spec_.frame_skip;

  // Gym builds the action Box from actuator_ctrlrange whether or not ctrllimited is set; a range
  // of (0, 0) means "none given" and leaves the action unbounded.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  action_low_.resize(spec_.nu);
  action_high_.resize(spec_.nu);
  for (int i = 0; i < spec_.nu; ++i) {
    const double lo = m->actuator_ctrlrange[2 * i];
    const double hi = m->actuator_ctrlrange[2 * i + 1];
    const bool has_range = lo < hi;
    action_low_[i] = has_range ? lo : -kInf;
    action_high_[i] = has_range ? hi : kInf;
  }
  reward_terms_.assign(spec_.reward_term_names.size(), 0.0);

  data_.reset(mj_makeData(m));
  if (!data_) {
    throw std::runtime_error(spec_.name + ": mj_makeData failed for model '" + model_.path + "'");
  }
  mj_forward(m, data_.get());
}

Task::~Task() = default;

const std::vector<EpisodeParameter>& Task::episode_parameters() const {
  static const std::vector<EpisodeParameter> kNone;
  return kNone;
}

int Task::body_id(const char* body_name) const {
  const int id = mj_name2id(model(), mjOBJ_BODY, body_name);
  if (id < 0) {
    throw std::runtime_error(spec_.name + ": model '" + model_.path + "' has no body '" +
                             body_name + "'");
  }
  return id;
}

void Task::validate_action(const double* action, int action_size) const {
  if (action_size != spec_.nu) {
    throw std::invalid_argument(spec_.name + ": action has " + std::to_string(action_size) +
                                " values, expected " + std::to_string(spec_.nu));
  }
  if (action == nullptr && action_size > 0) {
    throw std::invalid_argument(spec_.name + ": action is a null pointer");
  }
  for (int i = 0; i < action_size; ++i) {
    if (std::isfinite(action[i])) continue;
    const char* what = std::isnan(action[i]) ? "NaN" : (action[i] > 0 ? "+Inf" : "-Inf");
    throw std::invalid_argument(spec_.name + ": action[" + std::to_string(i) + "] is " + what);
  }
}

void Task::reset(double* obs_out) {
  const mjModel* m = model();
  mjData* d = data_.get();
  mj_resetData(m, d);  // qpos = qpos0, qvel = 0, ctrl = 0, time = 0
  reset_model(rng_, d->qpos, d->qvel);
  mj_forward(m, d);
  // mj_forward does not compute cfrc_ext; Gymnasium v4 reads it as left by mj_resetData (zeros)
  // in the first observation. Zero it explicitly so that this does not hinge on reset internals.
  mju_zero(d->cfrc_ext, 6 * m->nbody);
  elapsed_steps_ = 0;
  reward_terms_.assign(reward_terms_.size(), 0.0);
  if (obs_out != nullptr) observe(obs_out);
}

void Task::set_state(const double* qpos, const double* qvel) {
  const mjModel* m = model();
  mjData* d = data_.get();
  mju_copy(d->qpos, qpos, m->nq);
  mju_copy(d->qvel, qvel, m->nv);
  mj_forward(m, d);
}

void Task::observe_state(const double* qpos, const double* qvel, const double* previous_action,
                         double* obs_out) {
  set_state(qpos, qvel);
  if (spec_.uses_contact_forces) {
    const mjModel* m = model();
    mjData* d = data_.get();
    if (options_.zero_contact_forces) {
      mju_zero(d->cfrc_ext, 6 * m->nbody);
    } else {
      mj_rnePostConstraint(m, d);  // of the state just set, after its mj_forward
    }
  }
  set_previous_action(previous_action);
  observe(obs_out);
}

StepOutcome Task::step(const double* action, int action_size, double* obs_out) {
  validate_action(action, action_size);  // throws before anything is touched
  return step_validated(action, obs_out);
}

StepOutcome Task::step_validated(const double* action, double* obs_out) {
  const mjModel* m = model();
  mjData* d = data_.get();
  if (options_.clamp_actions) {
    for (int i = 0; i < spec_.nu; ++i) {
      const double a = action[i];
      d->ctrl[i] =
          a < action_low_[i] ? action_low_[i] : (a > action_high_[i] ? action_high_[i] : a);
    }
  } else {
    mju_copy(d->ctrl, action, spec_.nu);
  }
  double* terms = reward_terms_.data();
  before_step(d->ctrl, terms);
  for (int k = 0; k < spec_.frame_skip; ++k) mj_step(m, d);
  if (spec_.uses_contact_forces) {
    if (options_.zero_contact_forces) {
      mju_zero(d->cfrc_ext, 6 * m->nbody);
    } else {
      mj_rnePostConstraint(m, d);
    }
  }
  ++elapsed_steps_;

  StepOutcome out;
  out.terminated = after_step(d->ctrl, terms);
  for (double t : reward_terms_) out.reward += t;
  out.truncated = elapsed_steps_ >= max_episode_steps_;
  if (obs_out != nullptr) observe(obs_out);
  return out;
}

}  // namespace ppos::envs
