// Reacher: two-link arm reaching a random target; v2 rules (there is no v3).

#include <cmath>

#include "ppos/envs/task.hpp"

namespace ppos::envs {
namespace {

class Reacher final : public Task {
 public:
  Reacher(const LoadedModel& model, const TaskOptions& options)
      : Task(make_spec(), model, options),
        fingertip_(body_id("fingertip")),
        target_(body_id("target")) {}

 private:
  static constexpr double kQposNoise = 0.1;  // rad (arm), m (target entries, overwritten)
  static constexpr double kQvelNoise = 0.005;
  static constexpr double kGoalHalfWidth = 0.2;  // goal drawn in the square, kept inside the disc
  static constexpr double kGoalRadius = 0.2;

  static TaskSpec make_spec() {
    TaskSpec s;
    s.name = "Reacher";
    s.nq = 4;
    s.nv = 4;
    s.nu = 2;
    s.obs_dim = 11;
    s.frame_skip = 2;
    s.max_episode_steps = 50;
    s.reward_term_names = {"distance", "ctrl_cost"};
    return s;
  }

  void reset_model(TaskRng& rng, double* qpos, double* qvel) override {
    for (int i = 0; i < 4; ++i) qpos[i] += rng.uniform(-kQposNoise, kQposNoise);
    double gx = 0, gy = 0;
    do {
      gx = rng.uniform(-kGoalHalfWidth, kGoalHalfWidth);
      gy = rng.uniform(-kGoalHalfWidth, kGoalHalfWidth);
    } while (!(std::sqrt(gx * gx + gy * gy) < kGoalRadius));
    qpos[2] = gx;  // the target slides have ref = qpos0, so qpos[2:4] is the target's world xy
    qpos[3] = gy;
    for (int i = 0; i < 4; ++i) qvel[i] += rng.uniform(-kQvelNoise, kQvelNoise);
    qvel[2] = 0;
    qvel[3] = 0;
  }

  // Gym computes the reward before the physics step, from the pre-step body positions.
  void before_step(const double* ctrl, double* terms) override {
    const mjData* d = data();
    double dist_sq = 0;
    for (int k = 0; k < 3; ++k) {
      const double diff = d->xpos[3 * fingertip_ + k] - d->xpos[3 * target_ + k];
      dist_sq += diff * diff;
    }
    terms[0] = -std::sqrt(dist_sq);
    // Written as the fused multiply-add that GCC contracts it to on x86-64-v3 (where the
    // archived results were computed), so that a build without FMA (-DPPOS_MARCH=, another
    // processor) gives the same bits and tasks/Reacher.yaml's `fused: true` matches everywhere.
    terms[1] = -std::fma(ctrl[0], ctrl[0], ctrl[1] * ctrl[1]);
  }

  bool after_step(const double*, double*) override { return false; }

  // [cos q0, cos q1, sin q0, sin q1, target x, target y, qvel[0], qvel[1],
  //  xpos(fingertip) - xpos(target) (3)].
  void observe(double* obs) const override {
    const mjData* d = data();
    obs[0] = std::cos(d->qpos[0]);
    obs[1] = std::cos(d->qpos[1]);
    obs[2] = std::sin(d->qpos[0]);
    obs[3] = std::sin(d->qpos[1]);
    obs[4] = d->qpos[2];
    obs[5] = d->qpos[3];
    obs[6] = d->qvel[0];
    obs[7] = d->qvel[1];
    for (int k = 0; k < 3; ++k) obs[8 + k] = d->xpos[3 * fingertip_ + k] - d->xpos[3 * target_ + k];
  }

  int fingertip_, target_;
};

}  // namespace

std::unique_ptr<Task> make_Reacher(const LoadedModel& model, const TaskOptions& options) {
  return std::make_unique<Reacher>(model, options);
}

}  // namespace ppos::envs
