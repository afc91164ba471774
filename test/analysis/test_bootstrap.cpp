// The percentile bootstrap of a mean over seeds: the documented procedure, draw for draw (its
// reference repeats it in NumPy), reproducible, and degenerate samples handled.

#include <gtest/gtest.h>

#include <cmath>

#include "ppos/analysis/bootstrap.hpp"

namespace ppos::analysis {
namespace {

const std::vector<double> kValues = {2684.0, 2401.5, 2950.25, 2533.0, 2811.75};

TEST(Bootstrap, PercentileIntervalIsTheDocumentedProcedureDrawForDraw) {
  // test/analysis/reference_values.py bootstrap:
  //   draw for draw: (2510.6, 2841.6); 60%: (2596.55, 2758.15);
  //   seed 7, 999 resamples: (2509.85, 2839.5024999999996);
  //   scipy.stats.bootstrap percentile (its own generator): (2509.85, 2841.6).
  const BootstrapInterval i = bootstrap_mean_interval(kValues);
  EXPECT_EQ(i.n, 5u);
  EXPECT_DOUBLE_EQ(i.mean, 2676.1);
  EXPECT_NEAR(i.low, 2510.6, 1e-9);
  EXPECT_NEAR(i.high, 2841.6, 1e-9);
  const BootstrapInterval sixty = bootstrap_mean_interval(kValues, 0.6);
  EXPECT_NEAR(sixty.low, 2596.55, 1e-9);
  EXPECT_NEAR(sixty.high, 2758.15, 1e-9);
  const BootstrapInterval other = bootstrap_mean_interval(kValues, 0.95, 999, 7);
  EXPECT_NEAR(other.low, 2509.85, 1e-9);
  EXPECT_NEAR(other.high, 2839.5025, 1e-9);
}

TEST(Bootstrap, SameInputSameIntervalAndDegenerateSamples) {
  const BootstrapInterval a = bootstrap_mean_interval(kValues);
  const BootstrapInterval b = bootstrap_mean_interval(kValues);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  const BootstrapInterval flat = bootstrap_mean_interval({3.0, 3.0, 3.0});
  EXPECT_EQ(flat.low, 3.0);
  EXPECT_EQ(flat.high, 3.0);
  const BootstrapInterval one = bootstrap_mean_interval({4.0});
  EXPECT_EQ(one.mean, 4.0);
  EXPECT_TRUE(std::isnan(one.low) && std::isnan(one.high));
  EXPECT_THROW(bootstrap_mean_interval({}), std::invalid_argument);
  EXPECT_THROW(bootstrap_mean_interval(kValues, 1.0), std::invalid_argument);
  EXPECT_THROW(bootstrap_mean_interval(kValues, 0.95, 0), std::invalid_argument);
}

TEST(Bootstrap, LinearQuantileIsNumpysDefault) {
  // numpy.quantile([1, 2, 4, 8], [0, 0.25, 0.5, 0.9, 1]) = 1, 1.75, 3, 6.8, 8.
  const std::vector<double> sorted = {1, 2, 4, 8};
  EXPECT_DOUBLE_EQ(linear_quantile(sorted, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(linear_quantile(sorted, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(linear_quantile(sorted, 0.5), 3.0);
  EXPECT_NEAR(linear_quantile(sorted, 0.9), 6.8, 1e-12);
  EXPECT_DOUBLE_EQ(linear_quantile(sorted, 1.0), 8.0);
  EXPECT_THROW(linear_quantile({}, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace ppos::analysis
