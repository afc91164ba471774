#pragma once

/// @file
/// The MuJoCo task interface: one environment instance (one mjData) of a Gym-style locomotion or
/// control task. The task logic follows Gym's MuJoCo tasks: v3 rules where v3 exists, v2
/// otherwise, and v2 observation layouts (the paper's "-v2" tasks).

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ppos/envs/random.hpp"
#include "ppos/envs/task_options.hpp"

namespace ppos::envs {

/// One randomised model or noise parameter of the current episode (DescribedTask's domain
/// randomisation), e.g. {"body_mass/pole", 1.37}: a scale factor or an offset as the task
/// declares it.
struct EpisodeParameter {
  std::string name;
  double value = 0;
};

/// Outcome of one environment step.
struct StepOutcome {
  double reward = 0;        ///< sum of Task::reward_terms()
  bool terminated = false;  ///< the task's health rule failed (never set by the time limit)
  bool truncated = false;   ///< elapsed_steps() reached max_episode_steps()
};

/// A compiled MJCF model, shared read-only by every Task built from it, with the file it was
/// loaded from (named in error messages).
struct LoadedModel {
  std::shared_ptr<const mjModel> model;
  std::string path;
};

/// Facts a concrete task declares to the Task base class.
struct TaskSpec {
  std::string name;            ///< "HalfCheetah", ...
  int nq = 0, nv = 0, nu = 0;  ///< expected model sizes; a model that differs is rejected
  int nbody = 0;               ///< expected body count incl. world; 0 = not checked
  int obs_dim = 0;
  int frame_skip = 1;  ///< mj_step calls per env step
  int max_episode_steps = 1000;
  std::vector<std::string> reward_term_names;
  /// Whether the task reads cfrc_ext (then mj_rnePostConstraint runs after the substeps).
  bool uses_contact_forces = false;
  /// Whether the task has randomised parameters that TaskOptions::fixed_parameters may hold
  /// (DescribedTask); a task without them refuses fixed parameters.
  bool randomised = false;
};

/// One MuJoCo task instance (one mjData; the mjModel may be shared between instances).
///
/// Until the first reset() the state is the model's qpos0 with zero velocity. Not thread-safe:
/// one instance is used by one thread at a time (distinct instances may run concurrently, also
/// when they share the mjModel).
class Task {
 public:
  virtual ~Task();
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;

  const std::string& name() const { return spec_.name; }
  int obs_dim() const { return spec_.obs_dim; }
  int act_dim() const { return spec_.nu; }
  /// Lower action bounds [act_dim], from actuator_ctrlrange (-inf for an actuator without a
  /// control range).
  const std::vector<double>& action_low() const { return action_low_; }
  /// Upper action bounds [act_dim], from actuator_ctrlrange (+inf without a range).
  const std::vector<double>& action_high() const { return action_high_; }
  /// Duration of one env step in seconds: opt.timestep * frame_skip.
  double dt() const { return dt_; }
  int frame_skip() const { return spec_.frame_skip; }
  /// Time limit in steps (1000; Reacher 50; or TaskOptions::max_episode_steps).
  int max_episode_steps() const { return max_episode_steps_; }
  /// Steps since the last reset().
  int elapsed_steps() const { return elapsed_steps_; }

  /// Names of the reward terms, e.g. {"forward", "ctrl_cost"}. Every term is stored as the signed
  /// amount it adds to the reward: costs are negative (or zero), bonuses positive.
  const std::vector<std::string>& reward_term_names() const { return spec_.reward_term_names; }
  /// The last step's terms, in reward_term_names() order; their sum (in that order) is the reward.
  /// All zeros after reset().
  const std::vector<double>& reward_terms() const { return reward_terms_; }

  /// Restarts the task's random stream (reset noise, Reacher goal) from `seed`.
  void seed(std::uint64_t seed) { rng_.seed(seed); }

  /// Starts an episode: mj_resetData, the task's reset noise, mj_forward. Writes the first
  /// observation to `obs_out` [obs_dim] unless it is null.
  void reset(double* obs_out);

  /// Throws std::invalid_argument unless `action` holds act_dim() finite values, naming the task
  /// and the entry at fault ("HalfCheetah: action[3] is NaN").
  void validate_action(const double* action, int action_size) const;

  /// One env step: validates `action` [action_size] (size and finiteness; on failure nothing is
  /// changed), clips a copy to [action_low, action_high] (the caller's array is not modified),
  /// writes it to ctrl, runs frame_skip mj_step calls (no mj_forward afterwards, as Gym), computes
  /// reward, termination and truncation, and writes the new observation to `obs_out` [obs_dim]
  /// unless it is null. Control costs use the clipped action.
  StepOutcome step(const double* action, int action_size, double* obs_out);

  /// Writes the observation of the current mjData to `obs_out` [obs_dim].
  void observation(double* obs_out) const { observe(obs_out); }

  /// Sets qpos [nq] and qvel [nv] and runs mj_forward (Gym's set_state); elapsed_steps() is kept.
  void set_state(const double* qpos, const double* qvel);

  /// The observation of a given state, as a controller computes it from a robot's measurements:
  /// set_state(qpos, qvel) (mj_forward), the contact forces of that state where the task reads
  /// them (as step() computes or zeroes them), `previous_action` [act_dim] where the observation
  /// holds the previous action (null: zeros), then the task's own observation into `obs_out`
  /// [obs_dim]. For an observation of qpos, qvel and the previous action this is, bit for bit,
  /// what step() wrote for that state and action. Terms read from the kinematics (body and site
  /// positions, sensors, contact forces) are those of this state; step()'s are left by the last
  /// substep's mj_forward, one timestep older, as in Gym (no mj_forward after the substeps).
  void observe_state(const double* qpos, const double* qvel, const double* previous_action,
                     double* obs_out);

  /// Read-only access, e.g. for tf body poses.
  const mjModel* model() const { return model_.model.get(); }
  const mjData* data() const { return data_.get(); }
  /// The MJCF file the model was loaded from.
  const std::string& model_path() const { return model_.path; }
  const TaskOptions& options() const { return options_; }

  /// The randomised parameters drawn for the current episode, in a fixed order (the same names
  /// every episode); empty for a task without randomisation (all the C++ tasks).
  virtual const std::vector<EpisodeParameter>& episode_parameters() const;

 protected:
  /// Checks the model's sizes against `spec` (throws std::runtime_error naming the model file).
  Task(TaskSpec spec, LoadedModel model, const TaskOptions& options);

  /// Adds the task's reset noise. On entry qpos [nq] = qpos0 and qvel [nv] = 0 (they are mjData's
  /// arrays); mj_forward runs afterwards.
  virtual void reset_model(TaskRng& rng, double* qpos, double* qvel) = 0;

  /// Called after ctrl is written and before the substeps, e.g. to record the pre-step position.
  /// `ctrl` [act_dim] is the clipped action; `terms` [num_terms] may be filled here (Reacher).
  virtual void before_step(const double* ctrl, double* terms) {
    (void)ctrl;
    (void)terms;
  }

  /// Called after the substeps (and mj_rnePostConstraint where used): fills `terms` [num_terms]
  /// and returns whether the episode terminates.
  virtual bool after_step(const double* ctrl, double* terms) = 0;

  /// Writes the observation of the current mjData to `obs` [obs_dim].
  virtual void observe(double* obs) const = 0;

  /// observe_state(): the action [act_dim] (null: zeros) that the next observe() reports as the
  /// previous one. Only a task whose observation holds the previous action keeps it.
  virtual void set_previous_action(const double* action) { (void)action; }

  /// Writable mjData, for a task that changes the state or the controls in its hooks (reset_model
  /// may also reset it with mj_resetData; before_step may rewrite ctrl).
  mjData* mutable_data() { return data_.get(); }

  /// Id of the body `body_name`; throws std::runtime_error naming the task and the model file if
  /// the model has no such body.
  int body_id(const char* body_name) const;

  /// Whether cfrc_ext holds real contact forces (false under TaskOptions::zero_contact_forces).
  bool contact_forces_computed() const {
    return spec_.uses_contact_forces && !options_.zero_contact_forces;
  }

 private:
  // EnvPool validates every environment's action before it steps any, then steps them here.
  friend class EnvPool;

  /// step() for an action that validate_action() has accepted: act_dim() finite values.
  StepOutcome step_validated(const double* action, double* obs_out);

  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };

  TaskSpec spec_;
  LoadedModel model_;
  TaskOptions options_;
  std::unique_ptr<mjData, DataDeleter> data_;
  TaskRng rng_;
  std::vector<double> action_low_, action_high_;
  std::vector<double> reward_terms_;
  double dt_ = 0;
  int max_episode_steps_ = 0;
  int elapsed_steps_ = 0;
};

}  // namespace ppos::envs
