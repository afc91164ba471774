#pragma once

/// @file
/// The generic Task: one that executes a TaskPlan (a TaskDescription compiled against its
/// model), so that a task is a file rather than a class. Per step it runs the plan's index
/// arrays: no name lookups, no allocations.

#include <cstdint>
#include <memory>
#include <vector>

#include "ppos/envs/task.hpp"
#include "ppos/envs/task_plan.hpp"

namespace ppos::envs {

namespace detail {
/// The model a DescribedTask simulates, made before the Task base: the shared model, or the
/// task's own copy of it when the task randomises model parameters (mjModel is shared by a
/// pool's environments; randomising needs one per environment).
struct DescribedTaskModel {
  DescribedTaskModel(const TaskPlan& plan, const LoadedModel& shared, const TaskOptions& options);
  std::shared_ptr<mjModel> own;  ///< the copy, or null
  LoadedModel simulated;         ///< `own` or the shared model
};
}  // namespace detail

/// A Task that executes a TaskPlan.
///
/// Reset: mj_resetData, then (TaskOptions::randomise, or TaskOptions::fixed_parameters) the
/// episode's parameters from the task's random stream, in plan order, applied to the task's own
/// model copy (mj_setConst after a mass change); then the qpos noise, the targets, the qvel
/// noise and the targets' zero velocities. Step: the base class clips the action into ctrl;
/// with an action delay of k steps ctrl gets the action of k steps before (zeros at first) and
/// with action noise a normal draw per entry (clipped again); before-step terms and the
/// recorded positions of forward velocities; frame_skip mj_step calls; after-step terms and
/// the healthy ranges. The control cost is taken of the agent's (clipped) action. Observation
/// noise and action noise come from counter-based draws keyed by the episode (a word of the
/// task's stream at reset), the step and the entry, so re-reading an observation gives the
/// same values.
class DescribedTask final : private detail::DescribedTaskModel, public Task {
 public:
  /// Builds an instance on `model`, which must be the model `plan` was compiled against (or one
  /// of equal sizes). Throws std::invalid_argument for a fixed parameter the plan does not
  /// randomise (naming the closest one) and std::runtime_error for a model of other sizes.
  DescribedTask(std::shared_ptr<const TaskPlan> plan, const LoadedModel& model,
                const TaskOptions& options);

  const std::vector<EpisodeParameter>& episode_parameters() const override { return parameters_; }
  const TaskPlan& plan() const { return *plan_; }
  /// Whether this instance simulates its own copy of the model (it randomises the model).
  bool owns_model() const { return own != nullptr; }

 private:
  void reset_model(TaskRng& rng, double* qpos, double* qvel) override;
  void before_step(const double* ctrl, double* terms) override;
  bool after_step(const double* ctrl, double* terms) override;
  void observe(double* obs) const override;
  void set_previous_action(const double* action) override;

  void draw_parameters(TaskRng& rng);
  void apply_model_edits();
  double quantity(const TaskPlan::QuantityOp& q, const double* action) const;

  std::shared_ptr<const TaskPlan> plan_;
  bool randomise_ = false;
  std::vector<EpisodeParameter> parameters_;  ///< [plan.parameter_names.size()]
  std::vector<double> fixed_;                 ///< [same]; NaN where drawn
  std::vector<double> before_;                ///< [plan.before_slots]
  std::vector<double> action_;                ///< the agent's clipped action of this step
  std::vector<double> previous_action_;       ///< [nu]
  std::vector<double> delay_line_;            ///< [max_delay x nu], ring buffer
  int delay_ = 0, delay_head_ = 0;
  double observation_noise_ = 0, action_noise_ = 0;
  std::uint64_t observation_key_ = 0, action_key_ = 0;
};

/// Compiles `description` against `model` and builds one instance (compile_task_plan's errors).
std::unique_ptr<Task> make_described_task(const TaskDescription& description,
                                          const LoadedModel& model,
                                          const TaskOptions& options = {});

}  // namespace ppos::envs
