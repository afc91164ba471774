#pragma once
/// @file
/// The paper's Table 1 statistic in each of its plausible readings, side by side. "Mean of the
/// average return over 50 iterations around the best reward, +- standard deviation over ten
/// random seeds" leaves three things open:
/// - which returns: the test returns (the evaluation after each epoch, what Table 1 here uses)
///   or the training returns (per update, the mean return of the training episodes that ended
///   since the previous update: what Tianshou's trainer logged per collect);
/// - what an iteration is: an evaluation epoch, or a collect (one update);
/// - which standard deviation: the sample one (n - 1) or the population one (n).
///
/// Each reading scores a run by the mean over a window of `window` iterations centred on its
/// best value (centred_window(), as Table 1):
/// - test returns, per evaluation: Table 1 itself;
/// - training returns, per update: the updates after which training episodes had ended (an
///   update after which none had is no collect that returned episodes, and is left out);
/// - training returns, per evaluation epoch: the episode-weighted mean of the training returns
///   of the updates of each epoch (after the previous evaluation, up to and including this
///   one's environment steps), epochs without training episodes left out;
/// - test returns, per update: the window is `window` updates centred on the update after which
///   the best evaluation ran (evaluation e ran after the updates at or below its environment
///   steps), and the score the mean of the evaluations that ran in it.
/// A run without a value in a series (a bag recorded without episodes) has no score in its
/// readings and does not count in their n.

#include <cstddef>
#include <string>
#include <vector>

#include "ppos/analysis/table1.hpp"

namespace ppos::analysis {

/// Which returns a score averages.
enum class ReturnSeries { kTest, kTraining };
/// What one of the window's iterations is.
enum class IterationUnit { kEvaluation, kUpdate };

/// One reading of the statistic (the standard deviation is shown both ways for each).
struct Reading {
  ReturnSeries series = ReturnSeries::kTest;
  IterationUnit unit = IterationUnit::kEvaluation;
};

/// The four readings, Table 1's first: test/evaluation, test/update, training/update,
/// training/evaluation.
const std::vector<Reading>& all_readings();

/// "test returns, 50 evaluations around the best" and the like.
std::string describe_reading(const Reading& reading, std::size_t window);

/// One run's score under `reading`; NaN when the run has no value in that series. Throws
/// std::invalid_argument when window is 0.
double reading_score(const RunRecord& run, const Reading& reading, std::size_t window);

/// A cell of Table 1 under one reading.
struct ReadingSummary {
  std::size_t n = 0;            ///< runs with a score
  double mean = 0.0;            ///< NaN when n = 0
  double sample_std = 0.0;      ///< n - 1 denominator; NaN when n < 2
  double population_std = 0.0;  ///< n denominator; NaN when n = 0
};

/// `cell`'s runs scored by `reading` and summarised over seeds.
ReadingSummary summarize_reading(const Table1Cell& cell, const Reading& reading,
                                 std::size_t window);

/// Markdown: per task, one row per reading and standard deviation, one column per cell of the
/// task (each alpha of a method its own), then the paper's row; preceded by what the readings
/// are.
std::string readings_markdown(const Table1& table);

/// CSV: task,method,alpha,series,iteration,window,std_denominator,seeds,mean,std,paper_mean,
/// paper_std (series test|training, iteration evaluation|update, std_denominator n-1|n).
std::string readings_csv(const Table1& table);

}  // namespace ppos::analysis
