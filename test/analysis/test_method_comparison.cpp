#include <gtest/gtest.h>

#include <cmath>

#include "ppos/analysis/method_comparison.hpp"
#include "ppos/analysis/run_grouping.hpp"
#include "test_support.hpp"

namespace ppos::analysis {
namespace {

TEST(MethodComparison, TwoSidedPMatchesClosedForms) {
  // dof 1 (Cauchy): P(|T| >= 1) = 1/2. dof 2: P(T >= t) = (1 - t / sqrt(t^2 + 2)) / 2.
  EXPECT_NEAR(student_t_two_sided_p(1.0, 1.0), 0.5, 1e-12);
  EXPECT_NEAR(student_t_two_sided_p(-2.0, 2.0), 1.0 - 2.0 / std::sqrt(6.0), 1e-12);
  EXPECT_DOUBLE_EQ(student_t_two_sided_p(0.0, 5.0), 1.0);
  // Far in the tail the p value keeps its precision (not 1 - (1 - tiny)): dof 2, t = 1000.
  const double t = 1000.0;
  EXPECT_NEAR(student_t_two_sided_p(t, 2.0) / (1.0 - t / std::sqrt(t * t + 2.0)), 1.0, 1e-6);
  EXPECT_THROW(student_t_two_sided_p(1.0, 0.0), std::invalid_argument);
}

TEST(MethodComparison, WelchTestOfUnequalVariances) {
  // Means 3 and 6, variances 2.5 and 10 over 5 values each: squared standard errors 0.5 and
  // 2, t = -3 / sqrt(2.5), dof = 2.5^2 / (0.5^2 / 4 + 2^2 / 4) = 5.882; p from a numerical
  // integration of the t density (0.107531).
  const WelchTest w = welch_t_test({1, 2, 3, 4, 5}, {2, 4, 6, 8, 10});
  EXPECT_DOUBLE_EQ(w.difference, -3.0);
  EXPECT_NEAR(w.t, -3.0 / std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(w.dof, 6.25 / 1.0625, 1e-12);
  EXPECT_NEAR(w.p_value, 0.1075312, 1e-6);
  // Swapping the samples flips the sign only.
  const WelchTest swapped = welch_t_test({2, 4, 6, 8, 10}, {1, 2, 3, 4, 5});
  EXPECT_DOUBLE_EQ(swapped.t, -w.t);
  EXPECT_DOUBLE_EQ(swapped.p_value, w.p_value);
}

TEST(MethodComparison, WelchTestEdgeCases) {
  EXPECT_THROW(welch_t_test({1.0}, {1.0, 2.0}), std::invalid_argument);
  const WelchTest same = welch_t_test({2.0, 2.0}, {2.0, 2.0});
  EXPECT_EQ(same.t, 0.0);
  EXPECT_EQ(same.p_value, 1.0);
  const WelchTest apart = welch_t_test({3.0, 3.0}, {2.0, 2.0});
  EXPECT_TRUE(std::isinf(apart.t) && apart.t > 0);
  EXPECT_EQ(apart.p_value, 0.0);
}

TEST(MethodComparison, PaperCellsAreTheTable) {
  const auto cheetah = paper_table1_cell("HalfCheetah", "ppos");
  ASSERT_TRUE(cheetah.has_value());
  EXPECT_DOUBLE_EQ(cheetah->mean, 2684);
  EXPECT_DOUBLE_EQ(cheetah->std, 191.1);
  EXPECT_DOUBLE_EQ(paper_table1_cell("Reacher", "ppo")->mean, -4.306);
  EXPECT_DOUBLE_EQ(paper_table1_cell("Humanoid", "pporb")->std, 59.15);
  EXPECT_FALSE(paper_table1_cell("Hopper", "ppos").has_value());
  EXPECT_FALSE(paper_table1_cell("HalfCheetah", "trpo").has_value());
}

}  // namespace
}  // namespace ppos::analysis

namespace ppos::analysis {
namespace {

/// HalfCheetah runs of `method` scoring `scores` (one evaluation each).
void add_runs(std::vector<RunRecord>& runs, const std::string& method,
              const std::vector<double>& scores) {
  std::uint64_t seed = 0;
  for (double score : scores) {
    RunRecord run;
    run.source = method + "_" + std::to_string(seed);
    run.identity = test_support::identity("HalfCheetah", method, 0.3, seed++);
    run.identity.obs_dim = 17;
    run.identity.act_dim = 6;
    run.evaluations.push_back(test_support::evaluation(1, 1000, score));
    runs.push_back(run);
  }
}

TEST(MethodComparison, TableAgainstThePaperWithTests) {
  std::vector<RunRecord> runs;
  add_runs(runs, "ppo", {1, 2, 3, 4, 5});
  add_runs(runs, "pporb", {7.0});  // one seed: no interval, no test
  add_runs(runs, "ppos", {2, 4, 6, 8, 10});
  const Table1 table = compute_table1(group_runs(runs), 50);

  const std::string md = method_comparison_markdown(table);
  // PPO: mean 3, 95% CI 3 -/+ t_{0.975,4} sqrt(2.5 / 5) = 3 -/+ 2.776445 * 0.707107.
  EXPECT_NE(
      md.find("| HalfCheetah | PPO | 5 | 3.000 [1.037, 4.963] | 2625 ± 164.5 | 3.000 | 1.897 | "
              "5.882 | 0.1075 |\n"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| HalfCheetah | PPORB | 1 | 7.000 | 2341 ± 399.7 | | | | |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| HalfCheetah | PPOS | 5 | 6.000 [2.074, 9.926] | 2684 ± 191.1 | | | | |\n"),
            std::string::npos)
      << md;

  const std::string csv = method_comparison_csv(table);
  EXPECT_NE(csv.find("HalfCheetah,ppos,5,6,3.16227766017,2.07351367704,9.92648632296,"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",2684,191.1,ppo,3,1.8973665961,5.88235294118,0.10753"), std::string::npos)
      << csv;
  // No PPOS-against-PPORB row: PPORB has one seed.
  EXPECT_EQ(csv.find("pporb,3"), std::string::npos) << csv;
  EXPECT_NE(csv.find("HalfCheetah,pporb,1,7,nan,nan,nan,2341,399.7,,,,,\n"), std::string::npos)
      << csv;
}

}  // namespace
}  // namespace ppos::analysis
