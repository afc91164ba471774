#pragma once
/// @file
/// Every conversion between the package's structs and ppos/* messages, in one place: the
/// trainer node and ppos_train publish (or bag) the same messages from the same structs, the
/// simulator builds and reads its observations and actions here, the policy node its answers
/// and evaluations, the episode bag its steps. Stamps are given, not read from a clock:
/// ppos_train runs without a master. Tested without a roscore (test_message_conversion).

#include <ros/time.h>

#include <optional>
#include <string>
#include <vector>

#include "ppos/EnvAction.h"
#include "ppos/EnvInfo.h"
#include "ppos/EnvObservation.h"
#include "ppos/EnvState.h"
#include "ppos/Episode.h"
#include "ppos/Evaluation.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ppos/core/online_trainer.hpp"
#include "ppos/envs/env_pool.hpp"
#include "ppos/evaluation/policy_evaluator.hpp"
#include "ppos/training/episode_recording.hpp"
#include "ppos/training/stream_driver.hpp"
#include "ppos/training/training_run.hpp"

namespace ppos::nodes {

// --- The run: what the trainer publishes and bags ---------------------------------------------

/// A finished training episode; `reward_term_names` are the simulator's, in the order of
/// e.reward_terms; `sim` the namespace of the simulator it ran in (empty: in-process);
/// `parameter_names` its task's randomised parameters, in the order of e.parameter_values.
Episode to_message(const core::EpisodeSummary& e, const std::vector<std::string>& reward_term_names,
                   const ros::Time& stamp, const std::string& sim = {},
                   const std::vector<std::string>& parameter_names = {});

/// An update's statistics, with the collection rate and the update's time (StepOutcome) and
/// the run's time breakdown so far.
UpdateStats to_message(const core::UpdateStats& s, double steps_per_second, double update_seconds,
                       const training::RunTimes& times, const ros::Time& stamp);

/// A set of deterministic test episodes; `epoch` (1 for the first), `env_steps` and
/// `gradient_steps` are the trainer's when they ran (0 for an evaluation outside training).
Evaluation to_message(const evaluation::EvaluationResult& r, long epoch, long env_steps,
                      long gradient_steps, const ros::Time& stamp);

/// The identity of `run`: its task, learner settings, budget and where it starts from (a
/// resumed run's counters).
RunInfo run_info_message(const training::TrainingRun& run, const ros::Time& stamp);

/// The messages of one StreamDriver step: its episodes (named after the simulator), its update
/// and its evaluations, as the trainer publishes them on ~episodes, ~updates, ~evaluations.
struct RunMessages {
  std::vector<Episode> episodes;
  std::optional<UpdateStats> update;
  std::vector<Evaluation> evaluations;
};
RunMessages run_messages(const training::StreamDriver& driver, const training::StepReport& report,
                         const ros::Time& stamp);

// --- The lockstep stream: what a simulator runs, its observations and actions ----------------

/// What a simulator's env_info says it runs.
training::SimulatorInfo to_info(const EnvInfo::Response& e);

/// A simulator's observation message of one step of its pool: `batch` as EnvPool::step (or
/// reset) left it, `reward_term_names` and `parameter_names` the task's (EnvPool::
/// episode_parameter_names()), `actions_from` the caller id of the node whose actions produced
/// the step ("" for a reset). A reset message carries no episode parameters (no episode ended).
struct ObservationFields {
  std::uint64_t session = 0, step = 0;
  bool is_reset = false;
  std::string task;
  int num_envs = 0, obs_dim = 0;
  std::string actions_from;
  std::string frame_id;
};
EnvObservation to_message(const ObservationFields& f, const envs::StepBatch& batch,
                          const std::vector<std::string>& reward_term_names, const ros::Time& stamp,
                          const std::vector<std::string>& parameter_names = {});

/// What the driver (or the policy node) reads of an observation message published by
/// `publisher` and received at steady time `received_ns`: views into `msg`, which must outlive
/// the result.
training::ObservationView to_view(const EnvObservation& msg, const std::string& publisher,
                                  std::int64_t received_ns);

/// The action message of an answer (stamped as the observation it answers).
EnvAction to_message(const training::ActionsOut& a, const ros::Time& stamp);

/// What a simulator reads of an action message: a view into `msg` (session, step, sizes, the
/// actions unless `finished`).
training::ActionsOut to_actions(const EnvAction& msg);

// --- Recorded test episodes (episode bags) ------------------------------------------------------

/// Step `s` of a recorded episode of `task`: the observation reached (one environment), the
/// action that led to it (EnvAction of step t - 1), and the full state reached (EnvState).
EnvObservation recorded_observation(const training::RecordedStep& s, const std::string& task,
                                    const ros::Time& stamp);
EnvAction recorded_action(const training::RecordedStep& s, const ros::Time& stamp);
EnvState recorded_state(const training::RecordedStep& s, const std::string& task,
                        const ros::Time& stamp);

}  // namespace ppos::nodes
