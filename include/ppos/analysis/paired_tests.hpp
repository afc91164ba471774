#pragma once
/// @file
/// PPOS against PPO and against PPORB, seed by seed: a seed gives every method the same initial
/// networks and the same environment streams (test/core/test_seed_pairing.cpp), so the Table 1
/// scores of one seed are a pair, and the differences within pairs carry none of the spread
/// between seeds that an unpaired test (method_comparison.hpp's Welch) must carry.
///
/// Per task, every PPOS group (each alpha it was run with) against every PPO and PPORB group, on
/// the seeds both have: the paired t-test of the mean difference (PPOS − rival), its 95%
/// interval, the two-sided p value and, over every test of the table (all tasks, both rivals),
/// Holm's step-down adjustment; the effect size Hedges' g for paired data with its exact 95%
/// interval; and per cell (task, method) the percentile bootstrap interval of its mean.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "ppos/analysis/bootstrap.hpp"
#include "ppos/analysis/table1.hpp"

namespace ppos::analysis {

/// The paired t-test and effect size of differences d_1..d_n (one per seed).
///
/// Effect size: Hedges' g_z = J(n - 1) * mean(d) / s_d, the standardised mean difference of the
/// paired differences (s_d their sample standard deviation, n - 1 denominator; Cohen's d_z) with
/// Hedges' exact small-sample correction J(m) = Gamma(m/2) / (sqrt(m/2) Gamma((m-1)/2)). Its
/// interval is the exact 95% interval of the population value delta_z = mu_d / sigma_d: t =
/// d_z sqrt(n) has the noncentral t distribution of n - 1 degrees of freedom and noncentrality
/// delta_z sqrt(n), and the noncentralities at which the observed t is its 97.5% and 2.5%
/// quantiles, over sqrt(n), are the ends (Steiger and Fouladi 1997; Boost.Math's
/// non_central_t). The ends are not multiplied by J: the correction removes the bias of the point
/// estimate, and the interval already covers delta_z with probability 95%.
struct PairedTest {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  std::size_t n = 0;               ///< pairs (seeds both have); with none, everything is NaN
  double mean_difference = kNone;  ///< mean(d)
  double std_difference = kNone;   ///< s_d; NaN when n < 2
  double ci_low = kNone;           ///< 95% t interval of mean(d); NaN when n < 2
  double ci_high = kNone;          ///< NaN when n < 2
  double t = kNone;                ///< mean(d) / (s_d / sqrt(n)); +-inf when s_d = 0 < |mean(d)|
  double dof = kNone;              ///< n - 1
  double p_value = kNone;          ///< two-sided; NaN when n < 2
  double hedges_g = kNone;         ///< NaN when n < 3 (J(1) = 0) or s_d = 0
  double g_low = kNone;            ///< NaN where g is, or where the interval cannot be found
  double g_high = kNone;           ///< NaN where g is
};

/// The test of `differences`. Throws std::invalid_argument when it is empty.
PairedTest paired_t_test(const std::vector<double>& differences);

/// Hedges' exact correction J(m) for m > 1 degrees of freedom (NaN otherwise).
double hedges_correction(double dof);

/// Holm's step-down adjustment of `p` (Holm 1979): with the m finite values sorted ascending,
/// the i-th (from 1) becomes max over j <= i of min(1, (m - j + 1) p_(j)). NaN entries stay NaN
/// and are not counted in m.
std::vector<double> holm_adjust(const std::vector<double>& p);

/// One comparison of the table.
struct PairedComparison {
  const Table1Cell* ppos = nullptr;   ///< points into the Table1
  const Table1Cell* rival = nullptr;  ///< a PPO or PPORB cell of the same task
  std::vector<std::uint64_t> seeds;   ///< the seeds both have, ascending
  PairedTest test;                    ///< of PPOS − rival over `seeds`
  double p_holm = 0.0;                ///< adjusted over every comparison with a p value
};

/// Every comparison of `table`, in its row order (PPO before PPORB). A seed a cell holds twice
/// (the same run counted twice, which grouping_warnings() reports) is paired by its first run.
std::vector<PairedComparison> paired_comparisons(const Table1& table);

/// Markdown: the comparisons (difference, interval, t, dof, p, Holm's p, g with its interval),
/// then every cell's mean with its bootstrap interval; each preceded by what it is.
std::string paired_tests_markdown(const Table1& table);

/// CSV of the comparisons: task,method,alpha,vs_method,vs_alpha,pairs,seeds,mean_difference,
/// std_difference,ci95_low,ci95_high,t,dof,p_value,p_holm,hedges_g,g_ci95_low,g_ci95_high
/// (seeds ';'-separated).
std::string paired_tests_csv(const Table1& table);

/// The alpha rule (the paper's alpha(|O|) = 0.3333 exp(-0.0048 |O|), `alpha: auto`): per task
/// and method run with several alpha values, one of them auto (cell_alpha_is_auto()), every
/// other alpha against the auto cell on the seeds both have. In each comparison `ppos` is the
/// other alpha's cell and `rival` the auto cell (d = that alpha − auto); Holm's adjustment is
/// over every comparison of this family. Empty when no method has such an auto cell.
std::vector<PairedComparison> alpha_rule_comparisons(const Table1& table);

/// Markdown of alpha_rule_comparisons(), laid out as paired_tests_markdown()'s table; a sentence
/// saying there is nothing to compare when it is empty.
std::string alpha_rule_markdown(const Table1& table);

/// CSV of alpha_rule_comparisons(), with paired_tests_csv()'s columns (vs_alpha: the auto
/// cell's value).
std::string alpha_rule_csv(const Table1& table);

/// CSV of every cell's bootstrap interval: task,method,alpha,seeds,mean,boot_ci95_low,
/// boot_ci95_high.
std::string cell_bootstrap_csv(const Table1& table);

}  // namespace ppos::analysis
