#pragma once
/// @file
/// Percentile bootstrap confidence interval of a mean over seeds, fixed and reproducible: the
/// same values give the same interval on every machine and standard library.
///
/// The procedure, exactly (test/analysis/reference_values.py, section bootstrap, repeats it in
/// NumPy draw for draw): a std::mt19937 (whose output the C++ standard fixes) seeded with `seed`;
/// `resamples` times, n indices drawn with replacement, each from 32-bit words by Lemire's
/// multiply-shift with rejection (exactly uniform on 0..n-1), and the mean of the values they
/// pick; then the (1 - confidence)/2 and (1 + confidence)/2 quantiles of those means, linear
/// between order statistics (NumPy's default "linear", Hyndman and Fan's type 7), which is the
/// percentile interval of scipy.stats.bootstrap(method="percentile").

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ppos::analysis {

/// Resamples per interval.
inline constexpr std::size_t kBootstrapResamples = 10000;
/// The generator's seed of every interval of ppos_analyze (one constant, so that an interval does
/// not depend on which other cells were analysed, or in which order).
inline constexpr std::uint32_t kBootstrapSeed = 20220519;

/// A mean with its bootstrap interval.
struct BootstrapInterval {
  std::size_t n = 0;  ///< values (seeds)
  double mean = 0.0;
  double low = 0.0;   ///< NaN when n < 2: one value has no spread to resample
  double high = 0.0;  ///< NaN when n < 2
};

/// The mean of `values` and its percentile bootstrap interval at `confidence`. Throws
/// std::invalid_argument on an empty sample, a confidence outside (0, 1) or 0 resamples.
BootstrapInterval bootstrap_mean_interval(const std::vector<double>& values,
                                          double confidence = 0.95,
                                          std::size_t resamples = kBootstrapResamples,
                                          std::uint32_t seed = kBootstrapSeed);

/// Quantile `p` (0 <= p <= 1) of `sorted` (ascending, not empty), linear between order
/// statistics: position p (n - 1).
double linear_quantile(const std::vector<double>& sorted, double p);

}  // namespace ppos::analysis
