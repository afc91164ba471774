// The claims tables: per run the mean, late mean or final value of an update series; per cell
// the mean over seeds with its bootstrap interval.

#include <gtest/gtest.h>

#include <cmath>

#include "ppos/analysis/bootstrap.hpp"
#include "ppos/analysis/claims.hpp"
#include "ppos/analysis/output_files.hpp"
#include "ppos/analysis/run_grouping.hpp"
#include "test_support.hpp"

namespace ppos::analysis {
namespace {

/// 20 updates: max |r - 1| 0.01 k, clip fraction 0.02 k, entropy 2 - 0.01 k (k = 1 .. 20),
/// everything + `shift`, and a 21st update of NaN values (an empty update) after update 10.
RunRecord run_with_updates(std::uint64_t seed, double shift) {
  RunRecord run;
  run.source = "run" + std::to_string(seed);
  run.identity = test_support::identity("Ant", "ppos", 0.2, seed);
  run.evaluations.push_back(test_support::evaluation(1, 100, 1.0));
  for (int k = 1; k <= 20; ++k) {
    ppos::UpdateStats u;
    u.update = k;
    u.max_ratio_deviation = 0.01 * k + shift;
    u.clip_fraction = 0.02 * k + shift;
    u.entropy = 2.0 - 0.01 * k + shift;
    run.updates.push_back(u);
    if (k == 10) {
      ppos::UpdateStats empty = u;
      empty.max_ratio_deviation = empty.clip_fraction = empty.entropy = std::nan("");
      run.updates.push_back(empty);
    }
  }
  return run;
}

TEST(Claims, PerRunValuesLeaveNaNUpdatesOut) {
  const RunRecord run = run_with_updates(1, 0.0);
  // Mean of 0.01 .. 0.20 = 0.105; the last 10% of 20 updates are the last 2: 0.195.
  EXPECT_NEAR(claim_value(run, ClaimMeasure::kMaxRatioDeviationMean), 0.105, 1e-12);
  EXPECT_NEAR(claim_value(run, ClaimMeasure::kMaxRatioDeviationLate), 0.195, 1e-12);
  EXPECT_NEAR(claim_value(run, ClaimMeasure::kClipFractionMean), 0.21, 1e-12);
  EXPECT_NEAR(claim_value(run, ClaimMeasure::kClipFractionLate), 0.39, 1e-12);
  EXPECT_NEAR(claim_value(run, ClaimMeasure::kEntropyFinal), 1.8, 1e-12);
  EXPECT_NEAR(claim_value(run, ClaimMeasure::kEntropyMean), 1.895, 1e-12);
  // Eleven updates: the last 10% rounds up to two; one update: itself.
  RunRecord shorter = run;
  shorter.updates.resize(12);  // updates 1 .. 11 and the NaN one
  EXPECT_NEAR(claim_value(shorter, ClaimMeasure::kMaxRatioDeviationLate), 0.105, 1e-12);
  shorter.updates.resize(1);
  EXPECT_NEAR(claim_value(shorter, ClaimMeasure::kClipFractionLate), 0.02, 1e-12);
  shorter.updates.clear();
  EXPECT_TRUE(std::isnan(claim_value(shorter, ClaimMeasure::kEntropyFinal)));
}

TEST(Claims, CellsAreSeedMeansWithBootstrapIntervals) {
  std::vector<RunRecord> runs = {run_with_updates(1, 0.0), run_with_updates(2, 0.1),
                                 run_with_updates(3, 0.3)};
  const Table1 table = compute_table1(group_runs(runs), 50);
  const BootstrapInterval entropy = bootstrap_mean_interval({1.8, 1.9, 2.1});
  const std::string csv = claims_csv(table);
  EXPECT_NE(csv.find("Ant,ppos,0.2,entropy_final,3," + csv_number(entropy.mean) + "," +
                     csv_number(entropy.low) + "," + csv_number(entropy.high) + "\n"),
            std::string::npos)
      << csv;
  const std::string md = claims_markdown(table);
  EXPECT_NE(md.find("| task | method | seeds | max abs(r−1), all updates | max abs(r−1), last 10% "
                    "| clip fraction, all updates | clip fraction, last 10% | entropy, final | "
                    "entropy, mean |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| Ant | PPOS | 3 | 0.2383 ["), std::string::npos) << md;
}

}  // namespace
}  // namespace ppos::analysis
