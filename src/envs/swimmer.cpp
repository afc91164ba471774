// Swimmer: three-link swimmer in a viscous medium; never terminates.

#include "ppos/envs/task.hpp"

namespace ppos::envs {
namespace {

class Swimmer final : public Task {
 public:
  Swimmer(const LoadedModel& model, const TaskOptions& options)
      : Task(make_spec(), model, options) {}

 private:
  static constexpr double kForwardWeight = 1.0;
  static constexpr double kCtrlCostWeight = 1e-4;
  static constexpr double kResetNoise = 0.1;

  static TaskSpec make_spec() {
    TaskSpec s;
    s.name = "Swimmer";
    s.nq = 5;
    s.nv = 5;
    s.nu = 2;
    s.obs_dim = 8;
    s.frame_skip = 4;
    s.reward_term_names = {"forward", "ctrl_cost"};
    return s;
  }

  void reset_model(TaskRng& rng, double* qpos, double* qvel) override {
    for (int i = 0; i < 5; ++i) qpos[i] += rng.uniform(-kResetNoise, kResetNoise);
    for (int i = 0; i < 5; ++i) qvel[i] += rng.uniform(-kResetNoise, kResetNoise);
  }

  void before_step(const double*, double*) override { x_before_ = data()->qpos[0]; }

  bool after_step(const double* ctrl, double* terms) override {
    const double x_velocity = (data()->qpos[0] - x_before_) / dt();  // m/s
    terms[0] = kForwardWeight * x_velocity;
    terms[1] = -kCtrlCostWeight * (ctrl[0] * ctrl[0] + ctrl[1] * ctrl[1]);
    return false;
  }

  // [qpos[2:5], qvel[0:5]]: the sliders' positions are left out.
  void observe(double* obs) const override {
    const mjData* d = data();
    for (int i = 0; i < 3; ++i) obs[i] = d->qpos[2 + i];
    for (int i = 0; i < 5; ++i) obs[3 + i] = d->qvel[i];
  }

  double x_before_ = 0;  // slider1 before the substeps, m
};

}  // namespace

std::unique_ptr<Task> make_Swimmer(const LoadedModel& model, const TaskOptions& options) {
  return std::make_unique<Swimmer>(model, options);
}

}  // namespace ppos::envs
