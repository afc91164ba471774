// Table 1 in each reading: test or training returns, evaluations or updates as iterations, the
// standard deviation with n - 1 or n; hand-computed on a small run.

#include <gtest/gtest.h>

#include <cmath>

#include "ppos/analysis/run_grouping.hpp"
#include "ppos/analysis/table1_readings.hpp"
#include "test_support.hpp"

namespace ppos::analysis {
namespace {

constexpr Reading kTestPerEvaluation{ReturnSeries::kTest, IterationUnit::kEvaluation};
constexpr Reading kTestPerUpdate{ReturnSeries::kTest, IterationUnit::kUpdate};
constexpr Reading kTrainingPerUpdate{ReturnSeries::kTraining, IterationUnit::kUpdate};
constexpr Reading kTrainingPerEvaluation{ReturnSeries::kTraining, IterationUnit::kEvaluation};

/// Six updates at 100 .. 600 environment steps with training returns 1 (2 episodes), 5 (1),
/// none, 9 (1), 3 (3), 4 (1); evaluations at 150, 300, 450, 600 with test returns 10, 30, 20,
/// 25; everything + `shift`.
RunRecord hand_run(std::uint64_t seed, double shift) {
  RunRecord run;
  run.source = "run" + std::to_string(seed);
  run.identity = test_support::identity("HalfCheetah", "ppos", 0.3, seed);
  run.identity.obs_dim = 17;
  const double returns[] = {1, 5, 0, 9, 3, 4};
  const std::uint32_t episodes[] = {2, 1, 0, 1, 3, 1};
  for (int k = 0; k < 6; ++k) {
    ppos::UpdateStats u;
    u.update = k + 1;
    u.env_steps = 100u * (k + 1);
    run.updates.push_back(u);
    TrainingReturn r;
    r.update = u.update;
    r.env_steps = u.env_steps;
    r.episodes = episodes[k];
    if (episodes[k] > 0) r.mean_return = returns[k] + shift;
    run.training_returns.push_back(r);
  }
  const double tests[] = {10, 30, 20, 25};
  for (int e = 0; e < 4; ++e) {
    run.evaluations.push_back(test_support::evaluation(e + 1, 150u * (e + 1), tests[e] + shift));
  }
  return run;
}

TEST(Table1Readings, EachReadingScoresTheWindowAroundItsOwnBest) {
  const RunRecord run = hand_run(1, 0.0);
  // Test returns, 3 evaluations around the best (30, the second): (10 + 30 + 20) / 3.
  EXPECT_DOUBLE_EQ(reading_score(run, kTestPerEvaluation, 3), 20.0);
  // Test returns, 3 updates around the best's: the evaluations ran after 1, 3, 4 and 6 updates;
  // the best's window is positions 2 .. 4, which hold the second and third: (30 + 20) / 2.
  EXPECT_DOUBLE_EQ(reading_score(run, kTestPerUpdate, 3), 25.0);
  // Training returns per update, the empty update left out: [1, 5, 9, 3, 4], best 9:
  // (5 + 9 + 3) / 3.
  EXPECT_DOUBLE_EQ(reading_score(run, kTrainingPerUpdate, 3), 17.0 / 3.0);
  // Per epoch, episode-weighted: [1, 5, 9, (3 * 3 + 4) / 4 = 3.25], best 9: (5 + 9 + 3.25) / 3.
  EXPECT_DOUBLE_EQ(reading_score(run, kTrainingPerEvaluation, 3), 5.75);
  // A window as long as the run: every value.
  EXPECT_DOUBLE_EQ(reading_score(run, kTestPerUpdate, 50), 21.25);
  EXPECT_DOUBLE_EQ(reading_score(run, kTrainingPerUpdate, 50), 22.0 / 5.0);
  // Without training returns (a bag without episodes): no score.
  RunRecord untrained = run;
  untrained.training_returns.clear();
  EXPECT_TRUE(std::isnan(reading_score(untrained, kTrainingPerUpdate, 3)));
  EXPECT_TRUE(std::isnan(reading_score(untrained, kTrainingPerEvaluation, 3)));
  EXPECT_THROW(reading_score(run, kTestPerEvaluation, 0), std::invalid_argument);
}

TEST(Table1Readings, SpreadWithEitherDenominatorAndTheTables) {
  // Seed 2 is seed 1 + 6 in every series, so in every reading the scores differ by 6: mean
  // + 3, sample std 6 / sqrt(2) = 4.243, population std 3.
  std::vector<RunRecord> runs = {hand_run(1, 0.0), hand_run(2, 6.0)};
  const Table1 table = compute_table1(group_runs(runs), 3);
  ASSERT_EQ(table.cells.size(), 1u);
  const ReadingSummary s = summarize_reading(table.cells[0], kTrainingPerEvaluation, 3);
  EXPECT_EQ(s.n, 2u);
  EXPECT_DOUBLE_EQ(s.mean, 8.75);
  EXPECT_DOUBLE_EQ(s.sample_std, std::sqrt(18.0));
  EXPECT_DOUBLE_EQ(s.population_std, 3.0);

  const std::string md = readings_markdown(table);
  EXPECT_NE(md.find("#### HalfCheetah (|O| = 17)\n\n| reading | PPOS |\n|---|---|\n"
                    "| test returns, 3 evaluations (epochs) around the best; std n − 1 | "
                    "23.00 ± 4.243 (n=2) |\n"
                    "| test returns, 3 evaluations (epochs) around the best; std n | "
                    "23.00 ± 3.000 (n=2) |\n"
                    "| test returns, 3 updates (collects) around the best; std n − 1 | "
                    "28.00 ± 4.243 (n=2) |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| paper (ten seeds) | 2684 ± 191.1 |\n"), std::string::npos) << md;
  const std::string csv = readings_csv(table);
  EXPECT_NE(csv.find("HalfCheetah,ppos,0.3,training,update,3,n,2,8.66666666667,3,2684,191.1\n"),
            std::string::npos)
      << csv;

  // A run without training returns counts in the test readings only.
  runs.push_back(hand_run(3, 3.0));
  runs.back().training_returns.clear();
  const Table1 three = compute_table1(group_runs(runs), 3);
  EXPECT_EQ(summarize_reading(three.cells[0], kTestPerEvaluation, 3).n, 3u);
  EXPECT_EQ(summarize_reading(three.cells[0], kTrainingPerUpdate, 3).n, 2u);
}

}  // namespace
}  // namespace ppos::analysis
