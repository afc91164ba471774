#include <gtest/gtest.h>

#include "ppos/core/gae.hpp"

using namespace ppos::core;

namespace {
// Per-sample vectors in the rollout buffer's order t * N + i, written step by step.
Vector samples(std::initializer_list<double> values) {
  Vector v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index k = 0;
  for (double x : values) v(k++) = x;
  return v;
}
}  // namespace

// Hand-worked example, gamma = 0.9, lambda = 0.8 (gamma * lambda = 0.72).
// Env 0: step 1 terminates (no bootstrap), a new episode starts at step 2, and step 3 is
// truncated by the time limit, bootstrapping from V(final obs) = 3.0.
//   delta_3 = 4 + 0.9 * 3.0 - 2.0 = 4.7                  A_3 = 4.7
//   delta_2 = 3 + 0.9 * 2.0 - 1.5 = 3.3                  A_2 = 3.3 + 0.72 * 4.7 = 6.684
//   delta_1 = 2 + 0 - 1.0 = 1.0 (terminal)               A_1 = 1.0
//   delta_0 = 1 + 0.9 * 1.0 - 0.5 = 1.4                  A_0 = 1.4 + 0.72 * 1.0 = 2.12
// Env 1: no episode end, r = 1, V = 0: A_3 = 1, A_2 = 1.72, A_1 = 2.2384, A_0 = 2.611648.
TEST(Gae, HandWorkedExampleWithTerminationAndTruncation) {
  // Two environments, four steps; each line is one step: env 0, env 1.
  const Vector rewards = samples({1, 1, 2, 1, 3, 1, 4, 1});
  const Vector values = samples({0.5, 0, 1.0, 0, 1.5, 0, 2.0, 0});
  // next_values of env 0 at step 1 would be V(final obs of the terminated episode): ignored.
  const Vector next_values = samples({1.0, 0, 99.0, 0, 2.0, 0, 3.0, 0});
  const Vector terminated = samples({0, 0, 1, 0, 0, 0, 0, 0});
  const Vector truncated = samples({0, 0, 0, 0, 0, 0, 1, 0});
  Vector adv, ret;
  compute_gae(rewards, values, next_values, terminated, truncated, 2, 0.9, 0.8, adv, ret);
  ASSERT_EQ(adv.size(), 8);
  const auto at = [](const Vector& v, int t, int i) { return v(2 * t + i); };
  EXPECT_NEAR(at(adv, 0, 0), 2.12, 1e-12);
  EXPECT_NEAR(at(adv, 1, 0), 1.0, 1e-12);
  EXPECT_NEAR(at(adv, 2, 0), 6.684, 1e-12);
  EXPECT_NEAR(at(adv, 3, 0), 4.7, 1e-12);
  EXPECT_NEAR(at(adv, 0, 1), 2.611648, 1e-12);
  EXPECT_NEAR(at(adv, 1, 1), 2.2384, 1e-12);
  EXPECT_NEAR(at(adv, 2, 1), 1.72, 1e-12);
  EXPECT_NEAR(at(adv, 3, 1), 1.0, 1e-12);
  EXPECT_NEAR(at(ret, 0, 0), 2.62, 1e-12);
  EXPECT_NEAR(at(ret, 1, 0), 2.0, 1e-12);
  EXPECT_NEAR(at(ret, 2, 0), 8.184, 1e-12);
  EXPECT_NEAR(at(ret, 3, 0), 6.7, 1e-12);
}

TEST(Gae, TruncationDiffersFromTerminationOnlyByTheBootstrap) {
  const Vector r = samples({1.0}), v = samples({0.0}), nv = samples({5.0});
  const Vector yes = samples({1.0}), no = samples({0.0});
  Vector adv, ret;
  compute_gae(r, v, nv, yes, no, 1, 0.99, 0.95, adv, ret);
  EXPECT_DOUBLE_EQ(adv(0), 1.0);
  compute_gae(r, v, nv, no, yes, 1, 0.99, 0.95, adv, ret);
  EXPECT_DOUBLE_EQ(adv(0), 1.0 + 0.99 * 5.0);
}

TEST(Gae, RejectsMismatchedSizes) {
  const Vector a = Vector::Zero(6), b = Vector::Zero(4);
  Vector adv, ret;
  EXPECT_THROW(compute_gae(a, a, a, a, b, 2, 0.9, 0.9, adv, ret), std::invalid_argument);
  EXPECT_THROW(compute_gae(a, a, a, a, a, 4, 0.9, 0.9, adv, ret), std::invalid_argument);
  EXPECT_NO_THROW(compute_gae(a, a, a, a, a, 3, 0.9, 0.9, adv, ret));
}

TEST(Gae, AdvantageNormalisationGivesZeroMeanUnitStd) {
  Vector x(5);
  x << 1, 2, 3, 4, 10;
  normalize_advantages(x);
  EXPECT_NEAR(x.mean(), 0.0, 1e-12);
  EXPECT_NEAR(std::sqrt(x.array().square().mean()), 1.0, 1e-7);
}
