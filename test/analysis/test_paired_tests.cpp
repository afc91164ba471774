// Paired t-tests by seed, Hedges' g for paired data with its noncentral-t interval, Holm's
// adjustment and the per-cell bootstrap: against SciPy (test/analysis/reference_values.py; its
// noncentral t is integrated there, independently of Boost.Math).

#include <gtest/gtest.h>

#include <cmath>

#include "ppos/analysis/paired_tests.hpp"
#include "ppos/analysis/run_grouping.hpp"
#include "test_support.hpp"

namespace ppos::analysis {
namespace {

const std::vector<double> kPpos = {2684.0, 2401.5, 2950.25, 2533.0, 2811.75};
const std::vector<double> kPpo = {2500.0, 2450.0, 2700.5, 2390.0, 2600.25};

void expect_relative(double actual, double expected, double tolerance) {
  EXPECT_NEAR(actual, expected, tolerance * std::fabs(expected)) << "expected " << expected;
}

TEST(PairedTests, TTestAndEffectSizeMatchScipy) {
  // reference_values.py paired:
  //   d = [184.0, -48.5, 249.75, 143.0, 211.5] mean 147.95 sd 116.53170169528977
  //   t 2.8389378380155064 p 0.046918076513821357 ci 3.2567813555378677 292.6432186444621
  //   J, g, g_low, g_high = 0.7978845608028653, 1.0130034922124147, 0.015294521931748824,
  //                         2.453572355077336
  std::vector<double> d;
  for (std::size_t k = 0; k < kPpos.size(); ++k) d.push_back(kPpos[k] - kPpo[k]);
  const PairedTest t = paired_t_test(d);
  EXPECT_EQ(t.n, 5u);
  EXPECT_DOUBLE_EQ(t.mean_difference, 147.95);
  expect_relative(t.std_difference, 116.53170169528977, 1e-12);
  expect_relative(t.t, 2.8389378380155064, 1e-12);
  EXPECT_EQ(t.dof, 4.0);
  expect_relative(t.p_value, 0.046918076513821357, 1e-9);
  expect_relative(t.ci_low, 3.2567813555378677, 1e-9);
  expect_relative(t.ci_high, 292.6432186444621, 1e-10);
  expect_relative(t.hedges_g, 1.0130034922124147, 1e-12);
  expect_relative(t.g_low, 0.015294521931748824, 1e-7);
  expect_relative(t.g_high, 2.453572355077336, 1e-9);

  // A large effect over three pairs: g of [10, 12, 11] = 6.206085419025319, interval
  // [1.6571651407664982, 21.177332622217538] (t = 19.05).
  const PairedTest big = paired_t_test({10.0, 12.0, 11.0});
  expect_relative(big.hedges_g, 6.206085419025319, 1e-12);
  expect_relative(big.g_low, 1.6571651407664982, 1e-8);
  expect_relative(big.g_high, 21.177332622217538, 1e-8);
}

TEST(PairedTests, HedgesCorrectionIsTheExactOne) {
  // J(2) = 1/sqrt(pi) = 0.5641895835477563, J(4) = 0.7978845608028653, J(10) =
  // 0.9227456080530869; the approximation 1 - 3/(4m - 1) would give 0.5714, 0.8, 0.9231.
  EXPECT_NEAR(hedges_correction(2.0), 0.5641895835477563, 1e-14);
  EXPECT_NEAR(hedges_correction(4.0), 0.7978845608028653, 1e-14);
  EXPECT_NEAR(hedges_correction(10.0), 0.9227456080530869, 1e-14);
  EXPECT_TRUE(std::isnan(hedges_correction(1.0)));
}

TEST(PairedTests, FewOrAlikePairs) {
  const PairedTest one = paired_t_test({3.0});
  EXPECT_EQ(one.n, 1u);
  EXPECT_EQ(one.mean_difference, 3.0);
  EXPECT_TRUE(std::isnan(one.p_value) && std::isnan(one.t) && std::isnan(one.ci_low));
  const PairedTest two = paired_t_test({1.0, 3.0});
  EXPECT_EQ(two.dof, 1.0);
  // d = 1, 3: t = 2 / (sqrt(2) / sqrt(2)) = 2 on 1 dof (Cauchy): p = 1 - 2 atan(2) / pi.
  EXPECT_NEAR(two.t, 2.0, 1e-12);
  EXPECT_NEAR(two.p_value, 1.0 - 2.0 * std::atan(2.0) / M_PI, 1e-12);
  EXPECT_TRUE(std::isnan(two.hedges_g));  // J(1) = 0: no effect size from two pairs
  const PairedTest apart = paired_t_test({2.0, 2.0, 2.0});
  EXPECT_TRUE(std::isinf(apart.t) && apart.t > 0);
  EXPECT_EQ(apart.p_value, 0.0);
  EXPECT_TRUE(std::isnan(apart.hedges_g));
  const PairedTest same = paired_t_test({0.0, 0.0});
  EXPECT_EQ(same.t, 0.0);
  EXPECT_EQ(same.p_value, 1.0);
  EXPECT_THROW(paired_t_test({}), std::invalid_argument);
}

TEST(PairedTests, HolmStepsDownOverTheFiniteValues) {
  // reference_values.py paired: holm([0.01, 0.04, 0.03, 0.005]) = [0.03, 0.06, 0.06, 0.02].
  const double nan = std::nan("");
  const std::vector<double> adjusted = holm_adjust({0.01, 0.04, nan, 0.03, 0.005});
  ASSERT_EQ(adjusted.size(), 5u);
  EXPECT_NEAR(adjusted[0], 0.03, 1e-15);
  EXPECT_NEAR(adjusted[1], 0.06, 1e-15);
  EXPECT_TRUE(std::isnan(adjusted[2]));
  EXPECT_NEAR(adjusted[3], 0.06, 1e-15);
  EXPECT_NEAR(adjusted[4], 0.02, 1e-15);
  EXPECT_EQ(holm_adjust({0.6, 0.9}), (std::vector<double>{1.0, 1.0}));
}

/// HalfCheetah runs of `method`, one per (seed, score).
void add_runs(std::vector<RunRecord>& runs, const std::string& method,
              const std::vector<std::uint64_t>& seeds, const std::vector<double>& scores) {
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    RunRecord run;
    run.source = method + "_" + std::to_string(seeds[k]);
    run.identity = test_support::identity("HalfCheetah", method, 0.3, seeds[k]);
    run.evaluations.push_back(test_support::evaluation(1, 1000, scores[k]));
    runs.push_back(run);
  }
}

TEST(PairedTests, TheTablePairsBySeedAndAdjustsOverEveryTest) {
  // reference_values.py paired_table: PPOS − PPORB on seeds 1-3: mean 61.583333333333336,
  // t 0.9357197016679332, p 0.44819745531774824, CI [-221.59088733487206, 344.7575540015387],
  // g 0.30479666444800196 [-0.7427827841377902, 1.7241894910126092];
  // Holm over both: [0.09383615302764271, 0.44819745531774824].
  std::vector<RunRecord> runs;
  add_runs(runs, "ppos", {0, 1, 2, 3, 4}, kPpos);
  add_runs(runs, "ppo", {4, 3, 2, 1, 0}, {kPpo[4], kPpo[3], kPpo[2], kPpo[1], kPpo[0]});
  add_runs(runs, "pporb", {1, 2, 3, 9}, {2300.0, 2800.0, 2600.0, 1000.0});
  const Table1 table = compute_table1(group_runs(runs), 50);
  const std::vector<PairedComparison> c = paired_comparisons(table);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].rival->key.method, "ppo");
  EXPECT_EQ(c[0].seeds, (std::vector<std::uint64_t>{0, 1, 2, 3, 4}));
  EXPECT_DOUBLE_EQ(c[0].test.mean_difference, 147.95);
  expect_relative(c[0].p_holm, 0.09383615302764271, 1e-9);
  EXPECT_EQ(c[1].rival->key.method, "pporb");
  EXPECT_EQ(c[1].seeds, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_NEAR(c[1].test.mean_difference, 61.583333333333336, 1e-9);
  expect_relative(c[1].test.t, 0.9357197016679332, 1e-11);
  expect_relative(c[1].test.p_value, 0.44819745531774824, 1e-9);
  expect_relative(c[1].p_holm, 0.44819745531774824, 1e-9);
  expect_relative(c[1].test.ci_low, -221.59088733487206, 1e-9);
  expect_relative(c[1].test.hedges_g, 0.30479666444800196, 1e-11);
  expect_relative(c[1].test.g_low, -0.7427827841377902, 1e-8);
  expect_relative(c[1].test.g_high, 1.7241894910126092, 1e-8);

  const std::string md = paired_tests_markdown(table);
  EXPECT_NE(md.find("over the 2 tests of this table"), std::string::npos) << md;
  EXPECT_NE(md.find("| HalfCheetah | PPOS − PPO | 5 | 147.9 [3.257, 292.6] | 2.839 | 4.000 | "
                    "0.0469 | 0.0938 | 1.013 [0.01529, 2.454] |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| HalfCheetah | PPOS − PPORB | 3 | 61.58 [-221.6, 344.8] | 0.9357 | 2.000 | "
                    "0.4482 | 0.4482 | 0.3048 [-0.7428, 1.724] |\n"),
            std::string::npos)
      << md;
  // The cells' bootstrap intervals: PPOS's is the one of test_bootstrap.cpp.
  EXPECT_NE(md.find("| HalfCheetah | PPOS | 5 | 2676 [2511, 2842] |\n"), std::string::npos) << md;

  const std::string csv = paired_tests_csv(table);
  EXPECT_NE(csv.find("HalfCheetah,ppos,0.3,pporb,0.3,3,1;2;3,61.5833333333,"), std::string::npos)
      << csv;
  // Without a rival there is nothing to pair, and the tables say so.
  std::vector<RunRecord> alone;
  add_runs(alone, "ppos", {0, 1}, {1.0, 2.0});
  const std::string nothing = paired_tests_markdown(compute_table1(group_runs(alone), 50));
  EXPECT_EQ(nothing.rfind("Paired comparisons of the Table 1 scores by seed: no task has runs of "
                          "PPOS and of PPO or PPORB, nothing to pair.\n",
                          0),
            0u)
      << nothing;
  EXPECT_EQ(nothing.find("| task | comparison |"), std::string::npos) << nothing;

  const std::string cells = cell_bootstrap_csv(table);
  EXPECT_NE(cells.find("HalfCheetah,ppos,0.3,5,2676.1,2510.6,2841.6\n"), std::string::npos)
      << cells;
  EXPECT_NE(cells.find("HalfCheetah,ppo,,5,"), std::string::npos) << cells;
}

// The alpha rule's family: every other alpha of PPOS against its `auto` cell, seed by seed,
// Holm over that family alone (PPO is not in it). The differences are those of the table test
// above: alpha 0.3 − auto = PPOS − PPO there, alpha 0.1 − auto = PPOS − PPORB there.
TEST(PairedTests, TheAlphaRuleIsComparedWithEveryOtherAlphaOfItsSweep) {
  std::vector<RunRecord> runs;
  const auto add = [&](double alpha, const std::string& setting,
                       const std::vector<std::uint64_t>& seeds, const std::vector<double>& scores) {
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      RunRecord run;
      run.source = setting + "_" + std::to_string(seeds[k]);
      run.identity = test_support::identity("Ant", "ppos", alpha, seeds[k], setting);
      run.evaluations.push_back(test_support::evaluation(1, 1000, scores[k]));
      runs.push_back(run);
    }
  };
  const double rule = 0.3333 * std::exp(-0.0048 * 111);
  add(rule, "auto", {0, 1, 2, 3, 4}, kPpo);
  add(0.3, "0.3", {0, 1, 2, 3, 4}, kPpos);
  add(0.1, "0.1", {1, 2, 3}, {2551.5, 2850.75, 2323.0});
  add_runs(runs, "ppo", {0, 1, 2, 3, 4}, kPpo);
  Table1 table = compute_table1(group_runs(runs), 50);
  const std::vector<PairedComparison> c = alpha_rule_comparisons(table);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(*c[0].ppos->key.alpha, 0.1);
  EXPECT_TRUE(cell_alpha_is_auto(*c[0].rival));
  EXPECT_EQ(c[0].seeds, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_NEAR(c[0].test.mean_difference, 61.583333333333336, 1e-9);
  expect_relative(c[0].test.p_value, 0.44819745531774824, 1e-9);
  expect_relative(c[0].p_holm, 0.44819745531774824, 1e-9);
  EXPECT_EQ(*c[1].ppos->key.alpha, 0.3);
  EXPECT_DOUBLE_EQ(c[1].test.mean_difference, 147.95);
  expect_relative(c[1].p_holm, 0.09383615302764271, 1e-9);

  const std::string md = alpha_rule_markdown(table);
  EXPECT_NE(md.find("over the 2 tests of this table"), std::string::npos) << md;
  EXPECT_NE(md.find("| Ant | PPOS alpha=0.3 − PPOS alpha=0.195633 (auto) | 5 | 147.9 [3.257, "
                    "292.6] | 2.839 | 4.000 | 0.0469 | 0.0938 | 1.013 [0.01529, 2.454] |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(alpha_rule_csv(table).find("Ant,ppos,0.3,ppos,0.195633,5,0;1;2;3;4,147.95,"),
            std::string::npos)
      << alpha_rule_csv(table);

  // One run of the rule's value given by hand: the cell is no longer the rule's.
  runs[0].identity.alpha_setting = "0.195633";
  table = compute_table1(group_runs(runs), 50);
  EXPECT_TRUE(alpha_rule_comparisons(table).empty());
  EXPECT_EQ(alpha_rule_markdown(table).rfind("The alpha rule: no method was run", 0), 0u);
}

}  // namespace
}  // namespace ppos::analysis
