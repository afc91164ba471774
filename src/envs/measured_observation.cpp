// A task's observation from measured joints and a floating base, by the model's names.

#include "ppos/envs/measured_observation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace ppos::envs {

MeasuredObservation::MeasuredObservation(std::unique_ptr<Task> task) : task_(std::move(task)) {
  if (task_ == nullptr) throw std::invalid_argument("MeasuredObservation: no task given");
  const mjModel* m = task_->model();
  for (const ObservedJoint& j : observed_joints(*task_)) {
    const std::string what = task_->name() + ": the observation depends on ";
    if (j.name.empty()) {
      throw std::invalid_argument(what + "joint " + std::to_string(j.id) + " of model '" +
                                  task_->model_path() + "', which has no name to measure it by");
    }
    if (j.type == mjJNT_BALL) {
      throw std::invalid_argument(what + "ball joint '" + j.name +
                                  "', which one value per joint cannot carry");
    }
    if (j.type != mjJNT_FREE) {
      joints_.push_back(j);
    } else if (base_.empty()) {
      base_.push_back(j);
    } else {
      throw std::invalid_argument(what + "two free joints, '" + base_.front().name + "' and '" +
                                  j.name + "': one floating base is measured");
    }
  }
  qpos_.assign(m->qpos0, m->qpos0 + m->nq);
  qvel_.assign(static_cast<std::size_t>(m->nv), 0.0);
  entries_.assign(joints_.size(), -1);
}

std::string MeasuredObservation::set_joints(const std::vector<std::string>& names,
                                            const std::vector<double>& position,
                                            const std::vector<double>& velocity) {
  if (names != names_) {
    // Drivers publish the same names in the same order every time: look them up once.
    names_ = names;
    for (std::size_t i = 0; i < joints_.size(); ++i) {
      const auto it = std::find(names.begin(), names.end(), joints_[i].name);
      entries_[i] = it == names.end() ? -1 : static_cast<int>(it - names.begin());
    }
  }
  const auto count = [&](const std::vector<double>& values, const char* what) -> std::string {
    if (values.empty() || values.size() == names.size()) return "";
    return std::to_string(names.size()) + " names but " + std::to_string(values.size()) + " " +
           what;
  };
  if (std::string e = count(position, "positions"); !e.empty()) return e;
  if (std::string e = count(velocity, "velocities"); !e.empty()) return e;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const ObservedJoint& j = joints_[i];
    if (entries_[i] < 0) return "joint '" + j.name + "' is missing";
    if (j.position && position.empty()) return "joint '" + j.name + "' has no position";
    if (j.velocity && velocity.empty()) return "joint '" + j.name + "' has no velocity";
  }
  const mjModel* m = task_->model();
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const std::size_t e = static_cast<std::size_t>(entries_[i]);
    if (!position.empty()) qpos_[m->jnt_qposadr[joints_[i].id]] = position[e];
    if (!velocity.empty()) qvel_[m->jnt_dofadr[joints_[i].id]] = velocity[e];
  }
  return "";
}

void MeasuredObservation::set_base(const double* position, const double* orientation,
                                   const double* linear, const double* angular) {
  if (base_.empty()) return;
  const mjModel* m = task_->model();
  double* q = qpos_.data() + m->jnt_qposadr[base_.front().id];
  double* v = qvel_.data() + m->jnt_dofadr[base_.front().id];
  std::copy(position, position + 3, q);
  std::copy(orientation, orientation + 4, q + 3);
  mju_rotVecQuat(v, linear, orientation);  // base frame -> world frame
  std::copy(angular, angular + 3, v + 3);  // MuJoCo's free joint: in the base's frame
}

bool MeasuredObservation::finite() const {
  const auto all_finite = [](const std::vector<double>& values) {
    return std::all_of(values.begin(), values.end(), [](double x) { return std::isfinite(x); });
  };
  return all_finite(qpos_) && all_finite(qvel_);
}

void MeasuredObservation::observe(const double* previous_action, double* obs) {
  task_->observe_state(qpos_.data(), qvel_.data(), previous_action, obs);
}

}  // namespace ppos::envs
