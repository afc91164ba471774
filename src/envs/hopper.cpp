// Hopper: planar one-legged hopper; v3 reward and health rule.

#include <algorithm>

#include "ppos/envs/task.hpp"

namespace ppos::envs {
namespace {

class Hopper final : public Task {
 public:
  Hopper(const LoadedModel& model, const TaskOptions& options)
      : Task(make_spec(), model, options) {}

 private:
  static constexpr double kForwardWeight = 1.0;
  static constexpr double kHealthyReward = 1.0;
  static constexpr double kCtrlCostWeight = 1e-3;
  static constexpr double kStateMin = -100.0, kStateMax = 100.0;  // on state_vector()[2:], strict
  static constexpr double kHealthyZMin = 0.7;                     // torso z, m, strict
  static constexpr double kAngleMin = -0.2, kAngleMax = 0.2;      // torso pitch, rad, strict
  static constexpr double kVelocityClip = 10.0;                   // observation only
  static constexpr double kResetNoise = 0.005;

  static TaskSpec make_spec() {
    TaskSpec s;
    s.name = "Hopper";
    s.nq = 6;
    s.nv = 6;
    s.nu = 3;
    s.obs_dim = 11;
    s.frame_skip = 4;
    s.reward_term_names = {"forward", "ctrl_cost", "healthy"};
    return s;
  }

  void reset_model(TaskRng& rng, double* qpos, double* qvel) override {
    for (int i = 0; i < 6; ++i) qpos[i] += rng.uniform(-kResetNoise, kResetNoise);
    for (int i = 0; i < 6; ++i) qvel[i] += rng.uniform(-kResetNoise, kResetNoise);
  }

  void before_step(const double*, double*) override { x_before_ = data()->qpos[0]; }

  bool after_step(const double* ctrl, double* terms) override {
    const double x_velocity = (data()->qpos[0] - x_before_) / dt();  // m/s
    double ctrl_sq = 0;
    for (int i = 0; i < 3; ++i) ctrl_sq += ctrl[i] * ctrl[i];
    terms[0] = kForwardWeight * x_velocity;
    terms[1] = -kCtrlCostWeight * ctrl_sq;
    terms[2] = kHealthyReward;  // paid also on the terminating step (v3 quirk)
    return !healthy();
  }

  // Comparisons are written so that NaN fails them (v2's explicit finiteness check).
  bool healthy() const {
    const mjData* d = data();
    auto in_state_range = [](double s) { return kStateMin < s && s < kStateMax; };
    for (int i = 2; i < 6; ++i) {
      if (!in_state_range(d->qpos[i])) return false;
    }
    for (int i = 0; i < 6; ++i) {
      if (!in_state_range(d->qvel[i])) return false;
    }
    const double z = d->qpos[1], angle = d->qpos[2];
    return kHealthyZMin < z && kAngleMin < angle && angle < kAngleMax;
  }

  // [qpos[1:6], clip(qvel, -10, 10)].
  void observe(double* obs) const override {
    const mjData* d = data();
    for (int i = 0; i < 5; ++i) obs[i] = d->qpos[1 + i];
    for (int i = 0; i < 6; ++i) obs[5 + i] = std::clamp(d->qvel[i], -kVelocityClip, kVelocityClip);
  }

  double x_before_ = 0;  // rootx before the substeps, m
};

}  // namespace

std::unique_ptr<Task> make_Hopper(const LoadedModel& model, const TaskOptions& options) {
  return std::make_unique<Hopper>(model, options);
}

}  // namespace ppos::envs
