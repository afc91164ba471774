#pragma once
/// @file
/// Every conversion of the learner's structs to ppos/* messages, in one place: the trainer node
/// and ppos_train publish (or bag) the same messages from the same structs, and the policy node
/// its evaluations. Stamps are given, not read from a clock: ppos_train runs without a master.

#include <ros/time.h>

#include <string>
#include <vector>

#include "ppos/Episode.h"
#include "ppos/Evaluation.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ppos/core/online_trainer.hpp"
#include "ppos/evaluation/policy_evaluator.hpp"
#include "ppos/training/training_run.hpp"

namespace ppos::nodes {

/// A finished training episode; `reward_term_names` are the simulator's, in the order of
/// e.reward_terms; `sim` the namespace of the simulator it ran in (empty: in-process).
Episode to_message(const core::EpisodeSummary& e, const std::vector<std::string>& reward_term_names,
                   const ros::Time& stamp, const std::string& sim = {});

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

}  // namespace ppos::nodes
