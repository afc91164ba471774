#include "ppos/analysis/claims.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "ppos/analysis/bootstrap.hpp"
#include "ppos/analysis/output_files.hpp"

namespace ppos::analysis {

namespace {

constexpr double kLateShare = 0.1;

/// Every measure's CSV name and column title, in the tables' order.
struct MeasureNames {
  ClaimMeasure measure;
  const char* name;
  const char* label;
};
constexpr MeasureNames kMeasureNames[] = {
    {ClaimMeasure::kMaxRatioDeviationMean, "max_ratio_deviation_mean", "max abs(r−1), all updates"},
    {ClaimMeasure::kMaxRatioDeviationLate, "max_ratio_deviation_last10", "max abs(r−1), last 10%"},
    {ClaimMeasure::kClipFractionMean, "clip_fraction_mean", "clip fraction, all updates"},
    {ClaimMeasure::kClipFractionLate, "clip_fraction_last10", "clip fraction, last 10%"},
    {ClaimMeasure::kEntropyFinal, "entropy_final", "entropy, final"},
    {ClaimMeasure::kEntropyMean, "entropy_mean", "entropy, mean"},
};

const MeasureNames& names_of(ClaimMeasure measure) {
  for (const MeasureNames& m : kMeasureNames) {
    if (m.measure == measure) return m;
  }
  throw std::logic_error("unknown claim measure");
}

/// The per-update series a measure summarises, NaN left out.
std::vector<double> update_series(const RunRecord& run, ClaimMeasure measure) {
  std::vector<double> values;
  for (const ppos::UpdateStats& u : run.updates) {
    double x = u.entropy;
    if (measure == ClaimMeasure::kMaxRatioDeviationMean ||
        measure == ClaimMeasure::kMaxRatioDeviationLate) {
      x = u.max_ratio_deviation;
    } else if (measure == ClaimMeasure::kClipFractionMean ||
               measure == ClaimMeasure::kClipFractionLate) {
      x = u.clip_fraction;
    }
    if (!std::isnan(x)) values.push_back(x);
  }
  return values;
}

/// The bootstrap interval of `cell`'s runs' values (runs without one left out).
BootstrapInterval cell_interval(const Table1Cell& cell, ClaimMeasure measure) {
  std::vector<double> values;
  for (const RunScore& run : cell.runs) {
    const double x = claim_value(*run.run, measure);
    if (!std::isnan(x)) values.push_back(x);
  }
  if (values.empty()) {
    BootstrapInterval none;
    none.mean = none.low = none.high = std::numeric_limits<double>::quiet_NaN();
    return none;
  }
  return bootstrap_mean_interval(values);
}

}  // namespace

const std::vector<ClaimMeasure>& all_claim_measures() {
  static const std::vector<ClaimMeasure> kMeasures = [] {
    std::vector<ClaimMeasure> measures;
    for (const MeasureNames& m : kMeasureNames) measures.push_back(m.measure);
    return measures;
  }();
  return kMeasures;
}

std::string claim_measure_name(ClaimMeasure measure) {
  return names_of(measure).name;
}

std::string claim_measure_label(ClaimMeasure measure) {
  return names_of(measure).label;
}

double claim_value(const RunRecord& run, ClaimMeasure measure) {
  const std::vector<double> values = update_series(run, measure);
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::size_t first = 0;
  if (measure == ClaimMeasure::kEntropyFinal) {
    first = values.size() - 1;
  } else if (measure == ClaimMeasure::kMaxRatioDeviationLate ||
             measure == ClaimMeasure::kClipFractionLate) {
    const auto late = static_cast<std::size_t>(std::ceil(kLateShare * values.size()));
    first = values.size() - std::max<std::size_t>(late, 1);
  }
  double sum = 0.0;
  for (std::size_t k = first; k < values.size(); ++k) sum += values[k];
  return sum / static_cast<double>(values.size() - first);
}

std::string claims_markdown(const Table1& table) {
  std::ostringstream md;
  md << "The paper's claims about the update: PPOS keeps the likelihood ratio r nearer its clip "
        "range than PPO (max abs(r−1) of each update, and the fraction of samples with "
        "abs(r−1) > eps), and PPOS and PPORB end with lower policy entropy than PPO. Per run: "
        "the mean over its updates, over the last 10% of them, or the entropy after the last "
        "one; per cell: the mean over seeds with its 95% percentile-bootstrap interval ("
     << kBootstrapResamples << " resamples, generator seed " << kBootstrapSeed << ").\n\n";
  md << "| task | method | seeds |";
  for (ClaimMeasure m : all_claim_measures()) md << " " << claim_measure_label(m) << " |";
  md << "\n|---|---|---|";
  for (std::size_t k = 0; k < all_claim_measures().size(); ++k) md << "---|";
  md << "\n";
  for (const Table1Cell& cell : table.cells) {
    md << "| " << cell.key.task << " | " << cell_method_label(table, cell) << " | "
       << cell.runs.size() << " |";
    for (ClaimMeasure m : all_claim_measures()) {
      const BootstrapInterval b = cell_interval(cell, m);
      if (b.n == 0) {
        md << " — |";
        continue;
      }
      md << " " << format_with_interval(b.mean, b.low, b.high);
      if (b.n != cell.runs.size()) md << " (n=" << b.n << ")";
      md << " |";
    }
    md << "\n";
  }
  return md.str();
}

std::string claims_csv(const Table1& table) {
  std::ostringstream csv;
  csv << "task,method,alpha,measure,seeds,mean,boot_ci95_low,boot_ci95_high\n";
  for (const Table1Cell& cell : table.cells) {
    for (ClaimMeasure m : all_claim_measures()) {
      const BootstrapInterval b = cell_interval(cell, m);
      csv << cell_csv_key(cell) << "," << claim_measure_name(m) << "," << b.n << ","
          << csv_number(b.mean) << "," << csv_number(b.low) << "," << csv_number(b.high) << "\n";
    }
  }
  return csv.str();
}

}  // namespace ppos::analysis
