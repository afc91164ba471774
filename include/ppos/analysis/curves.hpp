#pragma once
/// @file
/// Learning curves: a run's series over environment steps, their aggregation over seeds on a
/// common grid of environment steps, and the CSV files the figures are drawn from.
///
/// Aggregation. Runs record their points at different environment steps (episodes end when
/// they end; a resumed or truncated run stops early), so each run is first resampled onto a
/// grid of equal-width bins of environment steps shared by every run of a task:
/// - a bin holding samples of the run takes their mean (this smooths the dense series, the
///   per-update ones, the way the paper's plots average over an epoch);
/// - an empty bin whose centre lies between two samples of the run takes the linear
///   interpolation between them at the centre (sparse series: one evaluation per epoch);
/// - a bin outside the run's range [first sample, last sample] has no value for that run:
///   nothing is extrapolated.
/// The grid points are the bin centres. At each point the mean over the runs that have a value
/// is taken, with the 60% confidence band of seed_statistics.hpp and the number of runs, so a
/// run that stopped early lowers n at the end of the curve rather than cutting every curve.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ppos/analysis/run_grouping.hpp"
#include "ppos/analysis/run_record.hpp"
#include "ppos/analysis/seed_statistics.hpp"

namespace ppos::analysis {

/// Default number of grid bins per task.
inline constexpr std::size_t kDefaultBins = 100;

/// The curves drawn and written for every group.
enum class CurveMetric {
  kEvaluationReturn,   ///< evaluation mean return (deterministic test episodes), per epoch
  kTrainingReturn,     ///< per update, the mean return of the training episodes that ended
                       ///< since the previous one (RunRecord::training_returns)
  kEntropy,            ///< policy entropy after each update, nats
  kClipFraction,       ///< fraction of samples with |r - 1| > eps, per update
  kMaxRatioDeviation,  ///< largest |r - 1|, per update
};

/// Every CurveMetric, in the order files and figures are produced.
const std::vector<CurveMetric>& all_curve_metrics();
/// File-name part of a metric, e.g. "evaluation_return".
std::string metric_name(CurveMetric metric);
/// Axis label of a metric, e.g. "evaluation return".
std::string metric_label(CurveMetric metric);

/// The counter the curves are drawn against (ppos_analyze --x): the environment steps of
/// every message, or its gradient steps (minibatch updates; the paper's trainer counted those).
enum class XAxis { kEnvSteps, kGradientSteps };
/// "env_steps" or "gradient_steps": the --x value and the CSV column name.
std::string axis_name(XAxis x);
/// Parses axis_name()'s output; throws std::invalid_argument naming the value otherwise.
XAxis parse_axis(const std::string& text);
/// Axis label of a figure, e.g. "environment steps".
std::string axis_label(XAxis x);

/// One sample of a series. `env_steps` holds the x value: environment steps, or gradient steps
/// when the series was extracted against XAxis::kGradientSteps.
struct CurvePoint {
  double env_steps = 0.0;
  double value = 0.0;
};
using Series = std::vector<CurvePoint>;

/// One run's series of `metric` against `x`, sorted by it.
Series extract_series(const RunRecord& run, CurveMetric metric, XAxis x = XAxis::kEnvSteps);

/// Equal-width bins of environment steps [0, max_env_steps]; bin i is
/// [i * width, (i + 1) * width), the last one closed on the right.
struct EnvStepGrid {
  std::size_t bins = kDefaultBins;
  double width = 1.0;  ///< environment steps per bin

  /// Grid of `bins` bins covering [0, max_env_steps] (a max of 0 gives width 1).
  /// Throws std::invalid_argument when bins is 0.
  static EnvStepGrid covering(double max_env_steps, std::size_t bins);
  double centre(std::size_t bin) const { return (static_cast<double>(bin) + 0.5) * width; }
  /// Bin holding `env_steps` (values past the end go to the last bin).
  std::size_t bin_of(double env_steps) const;
};

/// A grid for every run of `runs` and every metric: covers the largest environment-step count
/// any of them recorded.
EnvStepGrid grid_for_runs(const std::vector<const RunRecord*>& runs, std::size_t bins,
                          XAxis x = XAxis::kEnvSteps);

/// `series` resampled onto `grid` by the rule in this file's comment: one entry per bin,
/// empty where the run has no value.
std::vector<std::optional<double>> resample(const Series& series, const EnvStepGrid& grid);

/// One point of an aggregated curve.
struct AggregatePoint {
  double env_steps = 0.0;  ///< bin centre
  SeedSummary summary;     ///< over the runs with a value in this bin
};

/// Mean over runs, with 60% band, at every grid point where at least one run has a value.
std::vector<AggregatePoint> aggregate(const std::vector<Series>& runs, const EnvStepGrid& grid);

/// Aggregated curve as CSV: env_steps,mean,std,ci60_low,ci60_high,runs (NaN written as "nan":
/// gnuplot leaves such points out).
/// The first column is named axis_name(x).
std::string aggregate_csv(const std::vector<AggregatePoint>& points, XAxis x = XAxis::kEnvSteps);

/// Where the aggregated curve of `metric` for `key` is written, below the output directory:
/// `aggregate/<group stem>_<metric>.csv`.
std::string aggregate_csv_path(const std::string& out_dir, const GroupKey& key, CurveMetric metric);

/// Every run's curve on `grid` (resample()), one column per run, for the thin per-seed lines of
/// the figures: axis_name(x), then `names` (one per run); a row per bin where any run has a
/// value, "nan" where a run has none (gnuplot breaks its line there). Throws
/// std::invalid_argument when names and runs differ in number.
std::string seeds_csv(const std::vector<Series>& runs, const std::vector<std::string>& names,
                      const EnvStepGrid& grid, XAxis x = XAxis::kEnvSteps);

/// Where seeds_csv() of `metric` for `key` is written: `aggregate/<group stem>_<metric>_seeds.csv`.
std::string seeds_csv_path(const std::string& out_dir, const GroupKey& key, CurveMetric metric);

/// The raw series of one run as three CSV texts.
struct RunCsv {
  std::string evaluations;  ///< epoch,env_steps,mean_return,std_return,mean_length,episodes
  std::string episodes;     ///< env_steps,episode_return,length,terminated,mean_entropy
  std::string updates;  ///< update,env_steps,entropy,clip_fraction,max_ratio_deviation,approx_kl,
                        ///< policy_loss,value_loss,learning_rate,steps_per_second,
                        ///< train_episodes,train_return
};
RunCsv run_csv(const RunRecord& run);

/// Files written by write_curves(), relative paths below the output directory.
struct CurveFiles {
  std::vector<std::string> run_files;
  std::vector<std::string> aggregate_files;
};

/// Writes every run's raw series (`runs/<label>_{evaluations,episodes,updates}.csv`; a label
/// that two bags share gets a suffix "_2", "_3", ... in input order) and every
/// group's aggregated curves (aggregate_csv_path()) and per-seed curves (seeds_csv_path()), on
/// one grid per task so that the methods of a task share their x values. Creates the directories.
/// Throws std::runtime_error naming the file that cannot be written. The aggregated curves are
/// drawn against `x`.
CurveFiles write_curves(const std::vector<RunGroup>& groups, const std::string& out_dir,
                        std::size_t bins, XAxis x = XAxis::kEnvSteps);

}  // namespace ppos::analysis
