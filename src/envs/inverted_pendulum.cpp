// InvertedPendulum: cart-pole balancing; v2 rules (there is no v3).

#include <cmath>

#include "ppos/envs/task.hpp"

namespace ppos::envs {
namespace {

class InvertedPendulum final : public Task {
 public:
  InvertedPendulum(const LoadedModel& model, const TaskOptions& options)
      : Task(make_spec(), model, options) {}

 private:
  static constexpr double kAliveReward = 1.0;
  static constexpr double kMaxAngle = 0.2;  // |pole angle| beyond this terminates, rad
  static constexpr double kResetNoise = 0.01;

  static TaskSpec make_spec() {
    TaskSpec s;
    s.name = "InvertedPendulum";
    s.nq = 2;
    s.nv = 2;
    s.nu = 1;
    s.obs_dim = 4;
    s.frame_skip = 2;
    s.reward_term_names = {"alive"};
    return s;
  }

  void reset_model(TaskRng& rng, double* qpos, double* qvel) override {
    for (int i = 0; i < 2; ++i) qpos[i] += rng.uniform(-kResetNoise, kResetNoise);
    for (int i = 0; i < 2; ++i) qvel[i] += rng.uniform(-kResetNoise, kResetNoise);
  }

  bool after_step(const double*, double* terms) override {
    terms[0] = kAliveReward;  // paid also on the terminating step, as v2
    const mjData* d = data();
    const bool finite = std::isfinite(d->qpos[0]) && std::isfinite(d->qpos[1]) &&
                        std::isfinite(d->qvel[0]) && std::isfinite(d->qvel[1]);
    return !(finite && std::abs(d->qpos[1]) <= kMaxAngle);
  }

  // [cart position, pole angle, cart velocity, pole angular velocity].
  void observe(double* obs) const override {
    const mjData* d = data();
    obs[0] = d->qpos[0];
    obs[1] = d->qpos[1];
    obs[2] = d->qvel[0];
    obs[3] = d->qvel[1];
  }
};

}  // namespace

std::unique_ptr<Task> make_InvertedPendulum(const LoadedModel& model, const TaskOptions& options) {
  return std::make_unique<InvertedPendulum>(model, options);
}

}  // namespace ppos::envs
