// Humanoid: 3-D biped; v3 reward (with the capped contact cost) and termination,
// v2 observation (376).

#include <algorithm>

#include "ppos/envs/task.hpp"

namespace ppos::envs {
namespace {

class Humanoid final : public Task {
 public:
  Humanoid(const LoadedModel& model, const TaskOptions& options)
      : Task(make_spec(), model, options) {
    for (int b = 0; b < kNumBodies; ++b) total_mass_ += this->model()->body_mass[b];
  }

 private:
  static constexpr int kNumBodies = 14;  // incl. world
  static constexpr double kForwardWeight = 1.25;
  static constexpr double kHealthyReward = 5.0;
  static constexpr double kCtrlCostWeight = 0.1;
  static constexpr double kContactCostWeight = 5e-7;
  static constexpr double kContactCostMax = 10.0;
  static constexpr double kHealthyZMin = 1.0, kHealthyZMax = 2.0;  // strict, m
  static constexpr double kResetNoise = 0.01;

  static TaskSpec make_spec() {
    TaskSpec s;
    s.name = "Humanoid";
    s.nq = 24;
    s.nv = 23;
    s.nu = 17;
    s.nbody = kNumBodies;
    s.obs_dim = 22 + 23 + 10 * kNumBodies + 6 * kNumBodies + 23 + 6 * kNumBodies;  // 376
    s.frame_skip = 5;
    s.reward_term_names = {"forward", "ctrl_cost", "contact_cost", "healthy"};
    s.uses_contact_forces = true;
    return s;
  }

  void reset_model(TaskRng& rng, double* qpos, double* qvel) override {
    for (int i = 0; i < 24; ++i) qpos[i] += rng.uniform(-kResetNoise, kResetNoise);
    for (int i = 0; i < 23; ++i) qvel[i] += rng.uniform(-kResetNoise, kResetNoise);
  }

  // x of the whole-body centre of mass from xipos (lags qpos by the last substep, as in Gym), m.
  double com_x() const {
    const mjModel* m = model();
    const mjData* d = data();
    double weighted = 0;
    for (int b = 0; b < kNumBodies; ++b) weighted += m->body_mass[b] * d->xipos[3 * b];
    return weighted / total_mass_;
  }

  void before_step(const double*, double*) override { com_x_before_ = com_x(); }

  bool after_step(const double* ctrl, double* terms) override {
    const mjData* d = data();
    const double x_velocity = (com_x() - com_x_before_) / dt();  // m/s
    double ctrl_sq = 0;
    for (int i = 0; i < 17; ++i) ctrl_sq += ctrl[i] * ctrl[i];
    double contact_sq = 0;
    for (int i = 0; i < 6 * kNumBodies; ++i) contact_sq += d->cfrc_ext[i] * d->cfrc_ext[i];
    terms[0] = kForwardWeight * x_velocity;
    terms[1] = -kCtrlCostWeight * ctrl_sq;
    terms[2] = -std::min(kContactCostWeight * contact_sq, kContactCostMax);
    terms[3] = kHealthyReward;  // paid also on the terminating step (v3 quirk)
    const double z = d->qpos[2];
    return !(kHealthyZMin < z && z < kHealthyZMax);  // a NaN height is unhealthy
  }

  // [qpos[2:24] (22), qvel (23), cinert (14 x 10), cvel (14 x 6), qfrc_actuator (23),
  //  cfrc_ext (14 x 6)], MuJoCo layouts, body id order, no clipping.
  void observe(double* obs) const override {
    const mjData* d = data();
    double* o = obs;
    o = std::copy(d->qpos + 2, d->qpos + 24, o);
    o = std::copy(d->qvel, d->qvel + 23, o);
    o = std::copy(d->cinert, d->cinert + 10 * kNumBodies, o);
    o = std::copy(d->cvel, d->cvel + 6 * kNumBodies, o);
    o = std::copy(d->qfrc_actuator, d->qfrc_actuator + 23, o);
    std::copy(d->cfrc_ext, d->cfrc_ext + 6 * kNumBodies, o);
  }

  double total_mass_ = 0;    // kg
  double com_x_before_ = 0;  // m
};

}  // namespace

std::unique_ptr<Task> make_Humanoid(const LoadedModel& model, const TaskOptions& options) {
  return std::make_unique<Humanoid>(model, options);
}

}  // namespace ppos::envs
