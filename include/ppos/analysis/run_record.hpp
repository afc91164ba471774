#pragma once
/// @file
/// What one training bag or progress file says about its run: who the run is (its RunInfo) and
/// the series it recorded, as the generated message types the trainer published (msg/*.msg
/// documents every field). Those are plain structs, so the statistics and the aggregation built on
/// them are tested on data made in the test, without a bag or a roscore.

#include <string>
#include <vector>

#include "ppos/Episode.h"
#include "ppos/Evaluation.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ppos/analysis/training_returns.hpp"
#include "ppos/ros/run_bag_topics.hpp"

namespace ppos::analysis {

/// Topics of a training bag, as the trainer writes them (the run bag module's names).
using nodes::kEpisodesTopic;
using nodes::kEvaluationsTopic;
using nodes::kRunInfoTopic;
using nodes::kUpdatesTopic;

/// Everything the analysis uses from one bag.
struct RunRecord {
  std::string source;  ///< path of the bag it was read from (used in every message about it)
  /// The run's identity (its first run_info). Its test_policy is "deterministic" or
  /// "stochastic", empty in bags recorded before RunInfo had the field.
  ppos::RunInfo identity;
  std::vector<ppos::Evaluation> evaluations;  ///< sorted by epoch, one per epoch
  std::vector<ppos::Episode> episodes;        ///< sorted by env_steps
  std::vector<ppos::UpdateStats> updates;     ///< sorted by update
  /// One per update, in the order of `updates`: the progress file's train_* columns, or derived
  /// from `episodes` for a bag (training_returns_from_episodes()).
  std::vector<TrainingReturn> training_returns;
  /// True when the bag had to be recovered by scanning (unindexed or truncated file).
  bool recovered = false;
  /// Problems that did not stop the analysis of this bag (truncation, duplicates, ...).
  std::vector<std::string> warnings;
};

/// Whether `method`'s clipping function depends on alpha. PPO's does not, so PPO runs with
/// different recorded alpha values are still the same experiment.
bool method_uses_alpha(const std::string& method);

/// The evaluation mean returns in epoch order: the sequence Table 1's statistic is taken over.
std::vector<double> evaluation_returns(const RunRecord& run);

/// The updates' training returns in update order, without the updates after which no training
/// episode had ended (NaN): one value per rollout that returned episodes.
std::vector<double> update_training_returns(const RunRecord& run);

/// A short name for the run, safe in file names: `<task>_<method>[_alpha<a>]_seed<seed>`
/// (alpha only for methods that use it).
std::string run_label(const RunRecord& run);

/// `text` with every character outside [A-Za-z0-9._-] replaced by '_', so that task names
/// and the like can be used in file names.
std::string file_name_safe(const std::string& text);

/// Shortest decimal text of an alpha value that survives grouping (6 significant digits),
/// e.g. "0.3", "0.05", "0.306558".
std::string format_alpha(double alpha);

}  // namespace ppos::analysis
