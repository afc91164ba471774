#include <gtest/gtest.h>

#include <cmath>

#include "ppos/analysis/seed_statistics.hpp"

namespace ppos::analysis {
namespace {

TEST(SeedStatistics, MeanAndSampleStd) {
  // mean(2, 4, 4, 4, 5, 5, 7, 9) = 5; squared deviations sum to 32; 32 / 7 with n - 1.
  const std::vector<double> v = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(mean(v), 5.0);
  EXPECT_DOUBLE_EQ(sample_std(v), std::sqrt(32.0 / 7.0));
  EXPECT_TRUE(std::isnan(sample_std({3.0})));
  EXPECT_THROW(mean({}), std::invalid_argument);
}

TEST(SeedStatistics, StudentQuantileMatchesClosedFormsAndTables) {
  // dof 1 is the Cauchy distribution: tan(pi (p - 1/2)); dof 2: (2p-1) sqrt(2 / (4p(1-p))).
  EXPECT_NEAR(student_t_quantile(0.8, 1.0), std::tan(M_PI * 0.3), 1e-10);
  EXPECT_NEAR(student_t_quantile(0.8, 2.0), 0.6 * std::sqrt(2.0 / 0.64), 1e-10);
  // Tables: t_{0.8, 9} = 0.8834, t_{0.975, 9} = 2.2622, t_{0.95, 30} = 1.6973.
  EXPECT_NEAR(student_t_quantile(0.8, 9.0), 0.883404, 1e-5);
  EXPECT_NEAR(student_t_quantile(0.975, 9.0), 2.262157, 1e-5);
  EXPECT_NEAR(student_t_quantile(0.95, 30.0), 1.697261, 1e-5);
  // Large dof tends to the normal quantile z_{0.8} = 0.841621.
  EXPECT_NEAR(student_t_quantile(0.8, 1e6), 0.841621, 1e-5);
  EXPECT_NEAR(student_t_quantile(0.2, 9.0), -0.883404, 1e-5);
}

TEST(SeedStatistics, PopulationStdHasTheNDenominator) {
  // numpy.std([2, 4, 4, 4, 5, 5, 7, 9]) = 2.0 (ddof 0): sqrt(32 / 8).
  EXPECT_DOUBLE_EQ(population_std({2, 4, 4, 4, 5, 5, 7, 9}), 2.0);
  EXPECT_DOUBLE_EQ(population_std({3.0}), 0.0);
  EXPECT_THROW(population_std({}), std::invalid_argument);
}

TEST(SeedStatistics, UpperTailKeepsItsPrecisionFarOut) {
  // test/analysis/reference_values.py, section t_tails (scipy.stats.t.sf):
  //   sf(12, 3) = 0.000622507900394668, sf(40, 5) = 9.205981085886476e-08.
  EXPECT_NEAR(student_t_upper_tail(12.0, 3.0) / 0.000622507900394668, 1.0, 1e-10);
  EXPECT_NEAR(student_t_upper_tail(40.0, 5.0) / 9.205981085886476e-08, 1.0, 1e-10);
  EXPECT_NEAR(student_t_upper_tail(-12.0, 3.0), 1.0 - 0.000622507900394668, 1e-14);
  EXPECT_THROW(student_t_upper_tail(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(student_t_upper_tail(1.0, -2.0), std::invalid_argument);
}

TEST(SeedStatistics, SixtyPercentBandOfTwoSeeds) {
  // Seeds 1 and 3: mean 2, s = sqrt(2), half width t_{0.8,1} * s / sqrt(2) = tan(0.3 pi).
  const SeedSummary s = summarize_seeds({1.0, 3.0});
  EXPECT_EQ(s.n, 2u);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(2.0));
  EXPECT_NEAR(s.low, 2.0 - std::tan(M_PI * 0.3), 1e-10);
  EXPECT_NEAR(s.high, 2.0 + std::tan(M_PI * 0.3), 1e-10);
  const SeedSummary one = summarize_seeds({4.0});
  EXPECT_EQ(one.n, 1u);
  EXPECT_TRUE(std::isnan(one.low));
  EXPECT_THROW(summarize_seeds({1.0, 2.0}, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace ppos::analysis
