// Ant: quadruped; v3 reward and termination, v2 observation (111 with the
// clipped external contact forces).

#include <algorithm>
#include <cmath>

#include "ppos/envs/task.hpp"

namespace ppos::envs {
namespace {

class Ant final : public Task {
 public:
  Ant(const LoadedModel& model, const TaskOptions& options)
      : Task(make_spec(), model, options), torso_(body_id("torso")) {}

 private:
  static constexpr int kNumBodies = 14;  // incl. world; the cfrc_ext block is [14 x 6]
  static constexpr double kHealthyReward = 1.0;
  static constexpr double kCtrlCostWeight = 0.5;
  static constexpr double kContactCostWeight = 5e-4;
  static constexpr double kContactForceMin = -1.0, kContactForceMax = 1.0;
  static constexpr double kHealthyZMin = 0.2, kHealthyZMax = 1.0;  // inclusive, m
  static constexpr double kResetNoise = 0.1;

  static TaskSpec make_spec() {
    TaskSpec s;
    s.name = "Ant";
    s.nq = 15;
    s.nv = 14;
    s.nu = 8;
    s.nbody = kNumBodies;
    s.obs_dim = 13 + 14 + 6 * kNumBodies;  // 111
    s.frame_skip = 5;
    s.reward_term_names = {"forward", "ctrl_cost", "contact_cost", "healthy"};
    s.uses_contact_forces = true;
    return s;
  }

  static double clipped_force(double f) {
    return std::min(std::max(f, kContactForceMin), kContactForceMax);
  }

  // Noise goes on every qpos entry, the free joint's quaternion included (Gym does not
  // re-normalise it; MuJoCo normalises internally).
  void reset_model(TaskRng& rng, double* qpos, double* qvel) override {
    for (int i = 0; i < 15; ++i) qpos[i] += rng.uniform(-kResetNoise, kResetNoise);
    for (int i = 0; i < 14; ++i) qvel[i] += kResetNoise * rng.normal();
  }

  // Torso frame origin (Gym's get_body_com), from the last pipeline evaluation.
  void before_step(const double*, double*) override { x_before_ = data()->xpos[3 * torso_]; }

  bool after_step(const double* ctrl, double* terms) override {
    const mjData* d = data();
    const double x_velocity = (d->xpos[3 * torso_] - x_before_) / dt();  // m/s
    double ctrl_sq = 0;
    for (int i = 0; i < 8; ++i) ctrl_sq += ctrl[i] * ctrl[i];
    double contact_sq = 0;
    for (int i = 0; i < 6 * kNumBodies; ++i) {
      const double f = clipped_force(d->cfrc_ext[i]);
      contact_sq += f * f;
    }
    terms[0] = x_velocity;
    terms[1] = -kCtrlCostWeight * ctrl_sq;
    terms[2] = -kContactCostWeight * contact_sq;
    // v3 quirk: healthy_reward * (is_healthy or terminate_when_unhealthy) pays the bonus on every
    // step, the terminating one included.
    terms[3] = kHealthyReward;
    return !healthy();
  }

  bool healthy() const {
    const mjData* d = data();
    for (int i = 0; i < 15; ++i) {
      if (!std::isfinite(d->qpos[i])) return false;
    }
    for (int i = 0; i < 14; ++i) {
      if (!std::isfinite(d->qvel[i])) return false;
    }
    const double z = d->qpos[2];
    return kHealthyZMin <= z && z <= kHealthyZMax;
  }

  // [qpos[2:15] (13), qvel (14), clip(cfrc_ext, -1, 1) (14 bodies x 6, body id order)].
  void observe(double* obs) const override {
    const mjData* d = data();
    for (int i = 0; i < 13; ++i) obs[i] = d->qpos[2 + i];
    for (int i = 0; i < 14; ++i) obs[13 + i] = d->qvel[i];
    for (int i = 0; i < 6 * kNumBodies; ++i) obs[27 + i] = clipped_force(d->cfrc_ext[i]);
  }

  int torso_;
  double x_before_ = 0;  // torso x before the substeps, m
};

}  // namespace

std::unique_ptr<Task> make_Ant(const LoadedModel& model, const TaskOptions& options) {
  return std::make_unique<Ant>(model, options);
}

}  // namespace ppos::envs
