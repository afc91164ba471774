// Walker2d: planar biped; v3 reward and health rule.

#include <algorithm>

#include "ppos/envs/task.hpp"

namespace ppos::envs {
namespace {

class Walker2d final : public Task {
 public:
  Walker2d(const LoadedModel& model, const TaskOptions& options)
      : Task(make_spec(), model, options) {}

 private:
  static constexpr double kForwardWeight = 1.0;
  static constexpr double kHealthyReward = 1.0;
  static constexpr double kCtrlCostWeight = 1e-3;
  static constexpr double kHealthyZMin = 0.8, kHealthyZMax = 2.0;  // torso z, m, strict
  static constexpr double kAngleMin = -1.0, kAngleMax = 1.0;       // torso pitch, rad, strict
  static constexpr double kVelocityClip = 10.0;                    // observation only
  static constexpr double kResetNoise = 0.005;

  static TaskSpec make_spec() {
    TaskSpec s;
    s.name = "Walker2d";
    s.nq = 9;
    s.nv = 9;
    s.nu = 6;
    s.obs_dim = 17;
    s.frame_skip = 4;
    s.reward_term_names = {"forward", "ctrl_cost", "healthy"};
    return s;
  }

  void reset_model(TaskRng& rng, double* qpos, double* qvel) override {
    for (int i = 0; i < 9; ++i) qpos[i] += rng.uniform(-kResetNoise, kResetNoise);
    for (int i = 0; i < 9; ++i) qvel[i] += rng.uniform(-kResetNoise, kResetNoise);
  }

  void before_step(const double*, double*) override { x_before_ = data()->qpos[0]; }

  bool after_step(const double* ctrl, double* terms) override {
    const mjData* d = data();
    const double x_velocity = (d->qpos[0] - x_before_) / dt();  // m/s
    double ctrl_sq = 0;
    for (int i = 0; i < 6; ++i) ctrl_sq += ctrl[i] * ctrl[i];
    terms[0] = kForwardWeight * x_velocity;
    terms[1] = -kCtrlCostWeight * ctrl_sq;
    terms[2] = kHealthyReward;  // paid also on the terminating step (v3 quirk)
    // No state-range check for Walker2d; NaN fails the comparisons.
    const double z = d->qpos[1], angle = d->qpos[2];
    const bool healthy =
        kHealthyZMin < z && z < kHealthyZMax && kAngleMin < angle && angle < kAngleMax;
    return !healthy;
  }

  // [qpos[1:9], clip(qvel, -10, 10)].
  void observe(double* obs) const override {
    const mjData* d = data();
    for (int i = 0; i < 8; ++i) obs[i] = d->qpos[1 + i];
    for (int i = 0; i < 9; ++i) obs[8 + i] = std::clamp(d->qvel[i], -kVelocityClip, kVelocityClip);
  }

  double x_before_ = 0;  // rootx before the substeps, m
};

}  // namespace

std::unique_ptr<Task> make_Walker2d(const LoadedModel& model, const TaskOptions& options) {
  return std::make_unique<Walker2d>(model, options);
}

}  // namespace ppos::envs
