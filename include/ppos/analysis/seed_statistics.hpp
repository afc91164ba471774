#pragma once
/// @file
/// Statistics over the seeds (runs) of one experiment: mean, sample standard deviation and the
/// paper's 60% confidence band. The distributions are Boost.Math's.

#include <cstddef>
#include <vector>

namespace ppos::analysis {

/// Arithmetic mean. Throws std::invalid_argument on an empty sample.
double mean(const std::vector<double>& values);

/// Sample standard deviation, with the n - 1 (Bessel) denominator: seeds are a sample of the
/// possible runs, and with the few seeds of an RL study the population formula would
/// understate the spread noticeably (by 5% at ten seeds, 18% at three). NaN when n < 2.
double sample_std(const std::vector<double>& values);

/// Population standard deviation, with the n denominator (one of the readings of the paper's
/// "standard deviation over ten random seeds", table1_readings.hpp). Throws
/// std::invalid_argument on an empty sample; 0 for one value.
double population_std(const std::vector<double>& values);

/// P(T >= t) for Student's t with `dof` > 0 degrees of freedom (Boost.Math; the upper tail is
/// computed as such rather than as 1 - CDF, so that small p values keep their precision).
/// Throws std::invalid_argument for dof <= 0.
double student_t_upper_tail(double t, double dof);

/// Quantile `p` (0 < p < 1) of Student's t distribution with `dof` > 0 degrees of freedom
/// (Boost.Math). Throws std::invalid_argument outside those ranges.
double student_t_quantile(double p, double dof);

/// Mean over seeds with a two-sided confidence interval of that mean.
struct SeedSummary {
  std::size_t n = 0;  ///< seeds
  double mean = 0.0;
  double std = 0.0;   ///< sample standard deviation; NaN when n < 2
  double low = 0.0;   ///< lower end of the confidence interval; NaN when n < 2
  double high = 0.0;  ///< upper end; NaN when n < 2
};

/// Mean of `values` and its Student-t confidence interval at level `confidence`:
/// mean -/+ t_{(1+confidence)/2, n-1} * std / sqrt(n). The paper shades "the 60% confidence
/// interval" of its curves over ten seeds (seaborn's bootstrapped `ci=60`); the t interval is
/// its deterministic analytic counterpart. Throws std::invalid_argument on an empty sample or a
/// confidence outside (0, 1).
SeedSummary summarize_seeds(const std::vector<double>& values, double confidence = 0.6);

}  // namespace ppos::analysis
