#pragma once
/// @file
/// Is PPOS better than PPO and PPORB on a task? Welch's t-test on the Table 1 scores of two
/// methods' seeds, 95% confidence intervals of each cell, and the paper's own Table 1 beside
/// ours: the comparison docs/RESULTS.md is written from.

#include <optional>
#include <string>
#include <vector>

#include "ppos/analysis/table1.hpp"

namespace ppos::analysis {

/// Welch's unequal-variance t-test of mean(a) - mean(b).
struct WelchTest {
  double difference = 0.0;  ///< mean(a) - mean(b)
  double t = 0.0;           ///< difference / sqrt(s_a^2 / n_a + s_b^2 / n_b)
  double dof = 0.0;         ///< Welch-Satterthwaite degrees of freedom
  double p_value = 0.0;     ///< two-sided
};

/// Two-sided P(|T| >= |t|) for Student's t with `dof` > 0 degrees of freedom.
double student_t_two_sided_p(double t, double dof);

/// Welch's t-test of two samples of at least 2 values each. Throws std::invalid_argument on
/// smaller samples. Two samples without spread give t = +-inf (p = 0) when their means differ
/// and t = 0 (p = 1) when they are equal.
WelchTest welch_t_test(const std::vector<double>& a, const std::vector<double>& b);

/// The paper's Table 1 cell of `task` and `method` (ppo, pporb, ppos): mean and std over its
/// ten seeds. Empty for a task or method the paper did not report.
std::optional<SeedSummary> paper_table1_cell(const std::string& task, const std::string& method);

/// The paper's cell as the Markdown tables show it: "2684 ± 191.1", "—" when it has none.
std::string paper_cell_text(const std::string& task, const std::string& method);

/// Markdown: per task of `table`, each method's mean with its 95% confidence interval next to
/// the paper's mean ± std, then PPOS against PPO and against PPORB (difference, Welch's t, its
/// degrees of freedom and two-sided p). Cells with fewer than 2 seeds have no interval or test.
std::string method_comparison_markdown(const Table1& table);

/// The same as CSV: task,method,seeds,mean,std,ci95_low,ci95_high,paper_mean,paper_std,
/// vs_method,difference,t,dof,p_value (the last five empty for rows that are not PPOS).
std::string method_comparison_csv(const Table1& table);

}  // namespace ppos::analysis
