#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "ppos/analysis/bag_reader.hpp"
#include "ppos/analysis/table1.hpp"
#include "test_support.hpp"

namespace ppos::analysis {
namespace {

using test_support::TempDir;

void expect_window(const std::vector<double>& returns, std::size_t window, std::size_t best,
                   std::size_t begin, std::size_t end) {
  const ScoreWindow w = score_window(returns, window);
  EXPECT_EQ(w.best, best);
  EXPECT_EQ(w.begin, begin);
  EXPECT_EQ(w.end, end);
}

/// 60 evaluations peaking (value 100) at `peak`, falling by 1 per epoch away from it.
std::vector<double> peaked(std::size_t n, std::size_t peak) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = 100.0 - std::fabs(static_cast<double>(i) - static_cast<double>(peak));
  }
  return v;
}

TEST(ScoreWindow, CentredOnTheBestInTheMiddle) {
  // Best at 30 of 60, window 50: 25 before it, 24 after: [5, 55).
  expect_window(peaked(60, 30), 50, 30, 5, 55);
  // Its mean: deviations |i - 30| for i = 5..54 sum to (25*26/2) + (24*25/2) = 325 + 300 = 625,
  // so the mean is 100 - 625 / 50 = 87.5.
  EXPECT_DOUBLE_EQ(window_score(peaked(60, 30), 50), 87.5);
  // Odd window 5 around 4 of 10: [2, 7); even window 4 around 5: [3, 7) (best-2 .. best+1).
  expect_window(peaked(10, 4), 5, 4, 2, 7);
  expect_window(peaked(10, 5), 4, 5, 3, 7);
}

TEST(ScoreWindow, ShiftedInsideNearTheEnds) {
  // Best at 3: the window cannot start before 0, so [0, 50).
  expect_window(peaked(60, 3), 50, 3, 0, 50);
  // Best at 58: starting at 33 would end at 83 > 60, so it is shifted back to [10, 60).
  expect_window(peaked(60, 58), 50, 58, 10, 60);
  // The last evaluation best: [10, 60) as well; mean of 100 - (59 - i), i = 10..59: 100 - 24.5.
  expect_window(peaked(60, 59), 50, 59, 10, 60);
  EXPECT_DOUBLE_EQ(window_score(peaked(60, 59), 50), 75.5);
}

TEST(ScoreWindow, ShortRunsUseEverything) {
  expect_window(peaked(20, 7), 50, 7, 0, 20);
  expect_window(peaked(50, 49), 50, 49, 0, 50);
  EXPECT_DOUBLE_EQ(window_score({1.0, 2.0, 6.0}, 50), 3.0);
  EXPECT_DOUBLE_EQ(window_score({4.0}, 50), 4.0);
}

TEST(ScoreWindow, TiesTakeTheFirstAndNanIsNeverBest) {
  expect_window({1, 5, 2, 5, 1}, 1, 1, 1, 2);
  expect_window({NAN, 1, 3, 2}, 1, 2, 2, 3);
  EXPECT_THROW(score_window({}, 5), std::invalid_argument);
  EXPECT_THROW(score_window({1.0}, 0), std::invalid_argument);
}

TEST(FormatSignificant, FourDigitsLikeThePaper) {
  EXPECT_EQ(format_significant(2481.2), "2481");
  EXPECT_EQ(format_significant(473.34), "473.3");
  EXPECT_EQ(format_significant(53.678), "53.68");
  EXPECT_EQ(format_significant(-4.3061), "-4.306");
  EXPECT_EQ(format_significant(0.05312), "0.05312");
  EXPECT_EQ(format_significant(123456.0), "123456");
  EXPECT_EQ(format_significant(0.0), "0");
  EXPECT_EQ(format_significant(6.0), "6.000");
}

TEST(Table1, FromBagsEqualsHandComputation) {
  TempDir dir;
  std::vector<RunRecord> runs;
  for (const std::string& bag : test_support::write_hand_computed_bags(dir)) {
    runs.push_back(read_run_record(bag));
  }
  const std::vector<RunGroup> groups = group_runs(runs);
  const Table1 table = compute_table1(groups, 3);
  // The hand computation is in write_hand_computed_bags().
  EXPECT_EQ(table1_markdown(table), test_support::hand_computed_table1());
  EXPECT_EQ(table1_csv(table),
            "task,method,alpha,obs_dim,act_dim,seeds,mean,std,shown_in_table1\n"
            "Ant,ppos,0.2,111,8,1,3,nan,1\n"
            "HalfCheetah,ppo,,17,6,2,6,1.41421356237,1\n"
            "HalfCheetah,ppos,0.3,17,6,2,12,2.82842712475,1\n");
  // Per run: best epoch (1-based), its return, the epochs of the window and the score.
  const std::string scores = run_scores_csv(table);
  EXPECT_NE(scores.find("/cheetah_ppo_1.bag,HalfCheetah,ppo,0.3,1,6,3,9,2,4,5\n"),
            std::string::npos)
      << scores;
  EXPECT_NE(scores.find("/cheetah_ppo_2.bag,HalfCheetah,ppo,0.3,2,6,6,13,4,6,7\n"),
            std::string::npos)
      << scores;
  EXPECT_NE(scores.find("/cheetah_ppos_2.bag,HalfCheetah,ppos,0.3,2,6,4,15,3,5,14\n"),
            std::string::npos)
      << scores;
  EXPECT_EQ(alpha_sweep_markdown(table), "");
}

TEST(Table1, PaperOrderOfRowsAndColumns) {
  // Plain data, no bag: tasks out of order and a method the paper did not have.
  std::vector<RunRecord> runs;
  for (const char* task : {"Walker2d", "Reacher", "Humanoid", "Swimmer", "Ant", "HalfCheetah"}) {
    for (const char* method : {"ppos", "ppo", "pporb", "other"}) {
      RunRecord run;
      run.source = std::string(task) + "_" + method;
      run.identity.task = task;
      run.identity.method = method;
      run.evaluations.push_back(test_support::evaluation(1, 100, 1.0));
      runs.push_back(run);
    }
  }
  const Table1 table = compute_table1(group_runs(runs), 50);
  std::vector<std::string> tasks;
  for (const Table1Row& row : table.rows) tasks.push_back(row.task);
  EXPECT_EQ(tasks, (std::vector<std::string>{"Humanoid", "Ant", "HalfCheetah", "Swimmer", "Reacher",
                                             "Walker2d"}));
  EXPECT_EQ(table.methods, (std::vector<std::string>{"ppo", "pporb", "ppos", "other"}));
  EXPECT_NE(
      table1_markdown(table).find("| task | obs dim | act dim | PPO | PPORB | PPOS | OTHER |"),
      std::string::npos);
}

TEST(Table1, SeveralAlphaValuesShowTheBestAndASweepTable) {
  std::vector<RunRecord> runs;
  // Ant PPOS: alpha 0.1 scores 10 and 20 (mean 15), alpha 0.2 scores 30 and 40 (mean 35).
  const std::pair<double, double> runs_of[] = {{0.1, 10}, {0.1, 20}, {0.2, 30}, {0.2, 40}};
  std::uint64_t seed = 0;
  for (const auto& [alpha, score] : runs_of) {
    RunRecord run;
    run.source = "ant_" + std::to_string(seed);
    run.identity = test_support::identity("Ant", "ppos", alpha, ++seed, "x");
    run.evaluations.push_back(test_support::evaluation(1, 1000, score));
    runs.push_back(run);
  }
  const Table1 table = compute_table1(group_runs(runs), 50);
  ASSERT_EQ(table.rows.size(), 1u);
  // Both std: sqrt(((10-15)^2 + (20-15)^2) / 1) = sqrt(50) = 7.071.
  EXPECT_NE(
      table1_markdown(table).find("| Ant | 111 | 8 | — | — | 35.00 ± 7.071 (n=2, alpha=0.2) |"),
      std::string::npos)
      << table1_markdown(table);
  EXPECT_EQ(alpha_sweep_markdown(table),
            "Alpha sweep: the Table 1 statistic per alpha value (bold: the alpha shown in "
            "Table 1).\n\n| task | obs dim | method | alpha | return |\n|---|---|---|---|---|\n"
            "| Ant | 111 | PPOS | 0.1 | 15.00 ± 7.071 (n=2) |\n"
            "| Ant | 111 | PPOS | 0.2 | **35.00 ± 7.071 (n=2)** |\n");
}

// `alpha: auto` cells say so wherever their alpha is shown; a group that mixes it with the same
// value given explicitly does not.
TEST(Table1, AnAutoAlphaIsMarkedInTheSweepAndTheLabels) {
  const double rule = 0.3333 * std::exp(-0.0048 * 111);  // Ant's |O| = 111
  std::vector<RunRecord> runs;
  const std::tuple<double, std::string, double> runs_of[] = {
      {rule, "auto", 30}, {rule, "auto", 40}, {0.3, "0.3", 10}, {0.3, "0.3", 20}};
  std::uint64_t seed = 0;
  for (const auto& [alpha, setting, score] : runs_of) {
    RunRecord run;
    run.source = "ant_" + std::to_string(seed);
    run.identity = test_support::identity("Ant", "ppos", alpha, ++seed % 2, setting);
    run.evaluations.push_back(test_support::evaluation(1, 1000, score));
    runs.push_back(run);
  }
  const std::vector<RunGroup> groups = group_runs(runs);
  Table1 table = compute_table1(groups, 50);
  const std::string sweep = alpha_sweep_markdown(table);
  EXPECT_NE(sweep.find("| Ant | 111 | PPOS | 0.195633 (auto) | **35.00 ± 7.071 (n=2)** |"),
            std::string::npos)
      << sweep;
  EXPECT_NE(sweep.find("| Ant | 111 | PPOS | 0.3 | 15.00 ± 7.071 (n=2) |"), std::string::npos)
      << sweep;
  EXPECT_NE(table1_markdown(table).find("(n=2, alpha=0.195633 (auto))"), std::string::npos);
  ASSERT_EQ(table.cells.size(), 2u);
  EXPECT_EQ(cell_method_label(table, table.cells[0]), "PPOS alpha=0.195633 (auto)");
  EXPECT_EQ(cell_method_label(table, table.cells[1]), "PPOS alpha=0.3");

  runs[1].identity.alpha_setting = "0.195633";  // the rule's value, given by hand
  table = compute_table1(group_runs(runs), 50);
  EXPECT_EQ(cell_method_label(table, table.cells[0]), "PPOS alpha=0.195633");
  EXPECT_EQ(alpha_label(0.5, {}), "0.5");
}

TEST(RunGrouping, WarnsAboutTheSameSeedTwiceAndMixedSettings) {
  std::vector<RunRecord> runs(3);
  runs[0].identity = test_support::identity("Ant", "ppos", 0.2, 1, "0.2");
  runs[1].identity = runs[0].identity;
  runs[2].identity = runs[0].identity;
  runs[2].identity.seed = 2;
  runs[2].identity.eps = 0.1;
  for (std::size_t i = 0; i < runs.size(); ++i) runs[i].source = "run" + std::to_string(i);
  const std::vector<std::string> warnings = grouping_warnings(group_runs(runs));
  ASSERT_EQ(warnings.size(), 2u) << ::testing::PrintToString(warnings);
  EXPECT_NE(warnings[0].find("run2 differs from run0 in eps"), std::string::npos);
  EXPECT_NE(warnings[1].find("run1 and run0 are the same run (seed 1)"), std::string::npos);
}

TEST(Table1, PpoRunsWithDifferentRecordedAlphaAreOneGroup) {
  std::vector<RunRecord> runs(2);
  runs[0].identity = test_support::identity("Ant", "ppo", 0.196, 1, "auto");
  runs[1].identity = test_support::identity("Ant", "ppo", 0.3, 2, "0.3");
  for (RunRecord& run : runs) run.evaluations.push_back(test_support::evaluation(1, 1000, 1.0));
  const std::vector<RunGroup> groups = group_runs(runs);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_FALSE(groups[0].key.alpha.has_value());
  EXPECT_EQ(groups[0].runs.size(), 2u);
}

}  // namespace
}  // namespace ppos::analysis
