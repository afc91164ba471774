#pragma once
/// @file
/// The paper's Table 1: "mean of the average return over 50 iterations around the best reward,
/// +- standard deviation over ten random seeds", computed from evaluation returns, and its
/// Markdown rendering.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "ppos/analysis/run_grouping.hpp"
#include "ppos/analysis/seed_statistics.hpp"

namespace ppos::analysis {

/// Default number of evaluations (epochs) averaged around the best one, as in the paper.
inline constexpr std::size_t kDefaultWindow = 50;

/// The evaluations one run's score averages: indices [begin, end) of its epoch sequence.
struct ScoreWindow {
  std::size_t best = 0;   ///< index of the best evaluation (the first one on ties)
  std::size_t begin = 0;  ///< first index averaged
  std::size_t end = 0;    ///< one past the last index averaged
};

/// The window of `window` consecutive evaluations centred on the best one: it starts
/// window / 2 before the best (so for an even window the best is the first of the upper half,
/// indices best-25 .. best+24 for 50), and is shifted to stay inside the sequence when the
/// best is near either end. A sequence of at most `window` evaluations is used whole.
/// Throws std::invalid_argument when `returns` is empty or `window` is 0.
ScoreWindow score_window(const std::vector<double>& returns, std::size_t window);

/// The `window` consecutive indices of 0 .. count - 1 centred on `best` as score_window()
/// places them (all of them when count <= window), with `best` in ScoreWindow::best. Throws
/// std::invalid_argument when count or window is 0 or best >= count.
ScoreWindow centred_window(std::size_t best, std::size_t count, std::size_t window);

/// One run's Table 1 score: the mean of `returns` over score_window().
double window_score(const std::vector<double>& returns, std::size_t window);

/// A run's score with what it was computed from (for run_scores.csv).
struct RunScore {
  const RunRecord* run = nullptr;  ///< points into the caller's runs
  ScoreWindow window;
  double score = 0.0;
};

/// The Table 1 statistic of one group (task, method, alpha): the scores of its runs summarised
/// over seeds.
struct Table1Cell {
  GroupKey key;
  std::vector<RunScore> runs;
  SeedSummary summary;  ///< over the runs' scores
};

/// One row of the table: a task and, per method, the cell shown. When one method was run with
/// several alpha values, the cell shown is the alpha with the highest mean (the others are in
/// Table1::cells and in the alpha-sweep table).
struct Table1Row {
  std::string task;
  std::uint32_t obs_dim = 0;
  std::uint32_t act_dim = 0;
  std::map<std::string, std::size_t> shown;        ///< method -> index into Table1::cells
  std::map<std::string, std::size_t> alpha_count;  ///< method -> alpha values that were run
};

/// The whole table.
struct Table1 {
  std::size_t window = kDefaultWindow;
  std::vector<Table1Cell> cells;     ///< one per group, in paper order
  std::vector<std::string> methods;  ///< column order (paper order)
  std::vector<Table1Row> rows;       ///< row order (paper order)
};

/// Computes every group's statistic and lays out the rows. The RunScore::run pointers point
/// into the runs the groups were made from. Throws std::invalid_argument when window is 0
/// and std::runtime_error naming the bag when a run has no evaluations.
Table1 compute_table1(const std::vector<RunGroup>& groups, std::size_t window);

/// The scores of `cell`'s runs, in its order.
std::vector<double> cell_scores(const Table1Cell& cell);

/// The method of `cell` as the tables show it: "PPOS", or "PPOS alpha=0.2" when its task ran
/// that method with several alpha values.
std::string cell_method_label(const Table1& table, const Table1Cell& cell);

/// Every run of `cell` was given `alpha: auto` (the paper's rule of the observation size).
bool cell_alpha_is_auto(const Table1Cell& cell);

/// The alpha of `cell` as a CSV field: format_alpha(), empty for a method without alpha.
std::string cell_alpha_text(const Table1Cell& cell);

/// The first three fields of every per-cell CSV row: task,method,alpha.
std::string cell_csv_key(const Table1Cell& cell);

/// Number in the paper's style: 4 significant digits, never in exponent notation
/// (2481, 473.3, 53.68, -4.306; 12345 stays 12345).
std::string format_significant(double value, int digits = 4);

/// "12.30 [4.500, 20.10]": format_significant() of `value` and of the interval's ends; the value
/// alone when an end is NaN.
std::string format_with_interval(double value, double low, double high);

/// Table 1 as Markdown, laid out like the paper's: a row per task with obs dim, act dim, then
/// `mean ± std (n=seeds)` per method (bold for the best mean of a row with several methods;
/// "—" where a method was not run). Preceded by a line saying what the numbers are.
std::string table1_markdown(const Table1& table);

/// Markdown table of every (task, method) that was run with several alpha values: one row per
/// alpha with its statistic (the paper's Fig. 5/6 experiments in numbers). Empty when no
/// method was run with several alpha values.
std::string alpha_sweep_markdown(const Table1& table);

/// The Table 1 numbers as CSV: task,method,alpha,obs_dim,act_dim,seeds,mean,std.
std::string table1_csv(const Table1& table);

/// Every run's score as CSV: bag,task,method,alpha,seed,evaluations,best_epoch,best_return,
/// window_first_epoch,window_last_epoch,score.
std::string run_scores_csv(const Table1& table);

}  // namespace ppos::analysis
