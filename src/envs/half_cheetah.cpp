// HalfCheetah: planar runner; v3 reward, v2 observation; never terminates.

#include "ppos/envs/task.hpp"

namespace ppos::envs {
namespace {

class HalfCheetah final : public Task {
 public:
  HalfCheetah(const LoadedModel& model, const TaskOptions& options)
      : Task(make_spec(), model, options) {}

 private:
  static constexpr double kForwardWeight = 1.0;
  static constexpr double kCtrlCostWeight = 0.1;
  static constexpr double kResetNoise = 0.1;

  static TaskSpec make_spec() {
    TaskSpec s;
    s.name = "HalfCheetah";
    s.nq = 9;
    s.nv = 9;
    s.nu = 6;
    s.obs_dim = 17;
    s.frame_skip = 5;
    s.reward_term_names = {"forward", "ctrl_cost"};
    return s;
  }

  void reset_model(TaskRng& rng, double* qpos, double* qvel) override {
    for (int i = 0; i < 9; ++i) qpos[i] += rng.uniform(-kResetNoise, kResetNoise);
    for (int i = 0; i < 9; ++i) qvel[i] += kResetNoise * rng.normal();
  }

  void before_step(const double*, double*) override { x_before_ = data()->qpos[0]; }

  bool after_step(const double* ctrl, double* terms) override {
    const double x_velocity = (data()->qpos[0] - x_before_) / dt();  // m/s
    double sum_sq = 0;
    for (int i = 0; i < 6; ++i) sum_sq += ctrl[i] * ctrl[i];
    terms[0] = kForwardWeight * x_velocity;
    terms[1] = -kCtrlCostWeight * sum_sq;
    return false;
  }

  // [qpos[1:9], qvel[0:9]]: rootx is left out so the policy is translation invariant.
  void observe(double* obs) const override {
    const mjData* d = data();
    for (int i = 0; i < 8; ++i) obs[i] = d->qpos[1 + i];
    for (int i = 0; i < 9; ++i) obs[8 + i] = d->qvel[i];
  }

  double x_before_ = 0;  // rootx before the substeps, m
};

}  // namespace

std::unique_ptr<Task> make_HalfCheetah(const LoadedModel& model, const TaskOptions& options) {
  return std::make_unique<HalfCheetah>(model, options);
}

}  // namespace ppos::envs
