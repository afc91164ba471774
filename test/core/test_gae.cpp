#include <gtest/gtest.h>

#include "ppos/core/gae.hpp"

using namespace ppos::core;

// Hand-worked example, gamma = 0.9, lambda = 0.8 (gamma * lambda = 0.72).
// Env 0: step 1 terminates (no bootstrap), a new episode starts at step 2, and step 3 is
// truncated by the time limit, bootstrapping from V(final obs) = 3.0.
//   delta_3 = 4 + 0.9 * 3.0 - 2.0 = 4.7                  A_3 = 4.7
//   delta_2 = 3 + 0.9 * 2.0 - 1.5 = 3.3                  A_2 = 3.3 + 0.72 * 4.7 = 6.684
//   delta_1 = 2 + 0 - 1.0 = 1.0 (terminal)               A_1 = 1.0
//   delta_0 = 1 + 0.9 * 1.0 - 0.5 = 1.4                  A_0 = 1.4 + 0.72 * 1.0 = 2.12
// Env 1: no episode end, r = 1, V = 0: A_3 = 1, A_2 = 1.72, A_1 = 2.2384, A_0 = 2.611648.
TEST(Gae, HandWorkedExampleWithTerminationAndTruncation) {
  Matrix rewards(4, 2), values(4, 2), next_values(4, 2), terminated(4, 2), truncated(4, 2);
  rewards << 1, 1, 2, 1, 3, 1, 4, 1;
  values << 0.5, 0, 1.0, 0, 1.5, 0, 2.0, 0;
  // next_values(1, 0) would be V(final obs of the terminated episode): it must be ignored.
  next_values << 1.0, 0, 99.0, 0, 2.0, 0, 3.0, 0;
  terminated << 0, 0, 1, 0, 0, 0, 0, 0;
  truncated << 0, 0, 0, 0, 0, 0, 1, 0;
  Matrix adv, ret;
  compute_gae(rewards, values, next_values, terminated, truncated, 0.9, 0.8, adv, ret);
  EXPECT_NEAR(adv(0, 0), 2.12, 1e-12);
  EXPECT_NEAR(adv(1, 0), 1.0, 1e-12);
  EXPECT_NEAR(adv(2, 0), 6.684, 1e-12);
  EXPECT_NEAR(adv(3, 0), 4.7, 1e-12);
  EXPECT_NEAR(adv(0, 1), 2.611648, 1e-12);
  EXPECT_NEAR(adv(1, 1), 2.2384, 1e-12);
  EXPECT_NEAR(adv(2, 1), 1.72, 1e-12);
  EXPECT_NEAR(adv(3, 1), 1.0, 1e-12);
  EXPECT_NEAR(ret(0, 0), 2.62, 1e-12);
  EXPECT_NEAR(ret(1, 0), 2.0, 1e-12);
  EXPECT_NEAR(ret(2, 0), 8.184, 1e-12);
  EXPECT_NEAR(ret(3, 0), 6.7, 1e-12);
}

TEST(Gae, TruncationDiffersFromTerminationOnlyByTheBootstrap) {
  Matrix r(1, 1), v(1, 1), nv(1, 1), yes(1, 1), no(1, 1), adv, ret;
  r << 1.0;
  v << 0.0;
  nv << 5.0;
  yes << 1.0;
  no << 0.0;
  compute_gae(r, v, nv, yes, no, 0.99, 0.95, adv, ret);
  EXPECT_DOUBLE_EQ(adv(0, 0), 1.0);
  compute_gae(r, v, nv, no, yes, 0.99, 0.95, adv, ret);
  EXPECT_DOUBLE_EQ(adv(0, 0), 1.0 + 0.99 * 5.0);
}

TEST(Gae, RejectsMismatchedShapes) {
  Matrix a(3, 2), b(2, 2), adv, ret;
  EXPECT_THROW(compute_gae(a, a, a, a, b, 0.9, 0.9, adv, ret), std::invalid_argument);
}

TEST(Gae, AdvantageNormalisationGivesZeroMeanUnitStd) {
  Vector x(5);
  x << 1, 2, 3, 4, 10;
  normalize_advantages(x);
  EXPECT_NEAR(x.mean(), 0.0, 1e-12);
  EXPECT_NEAR(std::sqrt(x.array().square().mean()), 1.0, 1e-7);
}
