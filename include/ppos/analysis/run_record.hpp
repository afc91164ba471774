#pragma once
/// @file
/// What one training bag says about its run: who the run is (its RunInfo) and the series it
/// recorded. Plain data with no ROS types, so the statistics and the aggregation built on it
/// can be tested without a bag.

#include <cstdint>
#include <string>
#include <vector>

namespace ppos::analysis {

/// Topics of a training bag, as the trainer publishes them.
inline constexpr const char* kRunInfoTopic = "/ppos_trainer/run_info";
inline constexpr const char* kEpisodesTopic = "/ppos_trainer/episodes";
inline constexpr const char* kUpdatesTopic = "/ppos_trainer/updates";
inline constexpr const char* kEvaluationsTopic = "/ppos_trainer/evaluations";

/// Identity of a training run, as its trainer published it on `/ppos_trainer/run_info`.
struct RunIdentity {
  std::string task;           ///< e.g. "HalfCheetah"
  std::string method;         ///< "ppo", "pporb" or "ppos", as published (lower case)
  double alpha = 0.0;         ///< resolved clipping coefficient
  std::string alpha_setting;  ///< as given to the trainer: a number, "auto" or "default"
  double eps = 0.0;           ///< clip range
  std::uint64_t seed = 0;
  std::uint64_t total_steps = 0;  ///< environment-step budget
  std::uint32_t obs_dim = 0;
  std::uint32_t act_dim = 0;
  std::uint32_t num_envs = 0;
  std::string ppos_version;
  std::string config;  ///< the learner's configuration, "key = value" lines
};

/// One end-of-epoch evaluation (deterministic test episodes): the data Table 1 is built from.
struct EvaluationPoint {
  std::uint32_t epoch = 0;      ///< 1 for the first epoch
  std::uint64_t env_steps = 0;  ///< training environment steps when the evaluation ran
  std::uint32_t episodes = 0;   ///< test episodes averaged
  double mean_return = 0.0;
  double std_return = 0.0;
  double mean_length = 0.0;  ///< steps
};

/// One finished training episode.
struct EpisodePoint {
  std::uint64_t env_steps = 0;  ///< trainer's environment-step count when the episode ended
  double episode_return = 0.0;  ///< undiscounted
  std::uint32_t length = 0;     ///< steps
  bool terminated = false;      ///< ended in a terminal state (not a time limit)
  double mean_entropy = 0.0;    ///< nats
};

/// Statistics of one PPO/PPORB/PPOS update.
struct UpdatePoint {
  std::uint64_t update = 0;     ///< 1 for the first update
  std::uint64_t env_steps = 0;  ///< environment steps collected so far
  double entropy = 0.0;         ///< policy entropy after the update, nats
  double approx_kl = 0.0;
  double clip_fraction = 0.0;        ///< fraction of samples with |r - 1| > eps
  double max_ratio_deviation = 0.0;  ///< largest |r - 1|
  double policy_loss = 0.0;
  double value_loss = 0.0;
  double learning_rate = 0.0;
  double steps_per_second = 0.0;  ///< collection rate, environment steps per second
};

/// Everything the analysis uses from one bag.
struct RunRecord {
  std::string source;  ///< path of the bag it was read from (used in every message about it)
  RunIdentity identity;
  std::vector<EvaluationPoint> evaluations;  ///< sorted by epoch, one per epoch
  std::vector<EpisodePoint> episodes;        ///< sorted by env_steps
  std::vector<UpdatePoint> updates;          ///< sorted by update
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
