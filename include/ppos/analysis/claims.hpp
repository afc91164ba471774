#pragma once
/// @file
/// The paper's claims about the update, measured: PPOS keeps the likelihood ratio nearer its
/// clip range than PPO (its theorem; measured by the largest |r - 1| of each update and the
/// fraction of samples with |r - 1| > eps), and PPOS and PPORB end with lower policy entropy than
/// PPO. Per run one number per measure, per cell (task, method) their mean over seeds with its
/// percentile-bootstrap interval (bootstrap.hpp).

#include <string>
#include <vector>

#include "ppos/analysis/table1.hpp"

namespace ppos::analysis {

/// One number per run.
enum class ClaimMeasure {
  kMaxRatioDeviationMean,  ///< max |r - 1| of each update, mean over the run's updates
  kMaxRatioDeviationLate,  ///< the same over the last 10% of its updates (at least one)
  kClipFractionMean,       ///< fraction of samples with |r - 1| > eps, mean over updates
  kClipFractionLate,       ///< the same over the last 10% of updates
  kEntropyFinal,           ///< policy entropy after the last update (nats)
  kEntropyMean,            ///< policy entropy after each update, mean over the run
};

/// Every measure, in the tables' order.
const std::vector<ClaimMeasure>& all_claim_measures();
/// CSV name, e.g. "max_ratio_deviation_late".
std::string claim_measure_name(ClaimMeasure measure);
/// Markdown column title, e.g. "max abs(r−1), last 10%".
std::string claim_measure_label(ClaimMeasure measure);

/// `run`'s value of `measure` over its updates (updates whose value is NaN left out); NaN when
/// it has none.
double claim_value(const RunRecord& run, ClaimMeasure measure);

/// Markdown: one row per cell, a column per measure with its mean [95% bootstrap interval]
/// over the seeds that have it; preceded by what the measures are.
std::string claims_markdown(const Table1& table);

/// CSV: task,method,alpha,measure,seeds,mean,boot_ci95_low,boot_ci95_high.
std::string claims_csv(const Table1& table);

}  // namespace ppos::analysis
