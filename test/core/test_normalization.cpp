#include <gtest/gtest.h>

#include <cmath>

#include "ppos/core/reward_scaler.hpp"
#include "ppos/core/rng.hpp"
#include "ppos/core/running_mean_std.hpp"

using namespace ppos::core;

namespace {
Matrix random_batch(int rows, int cols, double shift, std::uint64_t seed) {
  Rng rng(seed);
  Matrix m(rows, cols);
  for (int k = 0; k < m.size(); ++k) m(k) = shift + 3.0 * rng.normal();
  return m;
}
}  // namespace

TEST(RunningMeanStd, ChunkedUpdatesEqualOneBatch) {
  const Matrix all = random_batch(4, 300, 2.0, 1);
  RunningMeanStd whole(4), chunked(4);
  whole.update(all);
  chunked.update(all.leftCols(1));
  chunked.update(all.middleCols(1, 120));
  chunked.update(all.rightCols(179));
  const Vector mean = all.rowwise().mean();
  const Vector var = (all.colwise() - mean).array().square().rowwise().mean();
  EXPECT_DOUBLE_EQ(whole.count(), 300.0);
  EXPECT_TRUE(whole.mean().isApprox(mean, 1e-12));
  EXPECT_TRUE(whole.var().isApprox(var, 1e-12));
  EXPECT_TRUE(chunked.mean().isApprox(mean, 1e-12));
  EXPECT_TRUE(chunked.var().isApprox(var, 1e-12));
}

TEST(RunningMeanStd, MergeOfTwoStreamsEqualsTheirUnion) {
  const Matrix a = random_batch(3, 100, -1.0, 2);
  const Matrix b = random_batch(3, 250, 4.0, 3);
  RunningMeanStd sa(3), sb(3), both(3);
  sa.update(a);
  sb.update(b);
  Matrix ab(3, 350);
  ab << a, b;
  both.update(ab);
  sa.merge(sb);
  EXPECT_DOUBLE_EQ(sa.count(), 350.0);
  EXPECT_TRUE(sa.mean().isApprox(both.mean(), 1e-12));
  EXPECT_TRUE(sa.var().isApprox(both.var(), 1e-12));
  RunningMeanStd empty(3);
  sa.merge(empty);
  EXPECT_DOUBLE_EQ(sa.count(), 350.0);
  EXPECT_THROW(sa.merge(RunningMeanStd(2)), std::invalid_argument);
  EXPECT_THROW(sa.update(Matrix::Zero(2, 5)), std::invalid_argument);
}

TEST(ObservationNormalizer, NormalisesClipsAndFreezes) {
  ObservationNormalizer norm(2, true, 2.0);
  const Matrix batch = random_batch(2, 1000, 5.0, 4);
  norm.update(batch);
  Matrix out;
  norm.normalize(batch, out);
  EXPECT_NEAR(out.row(0).mean(), 0.0, 0.02);
  EXPECT_LE(out.maxCoeff(), 2.0);
  EXPECT_GE(out.minCoeff(), -2.0);
  Matrix far(2, 1);
  far << 1e6, -1e6;
  norm.normalize(far, out);
  EXPECT_DOUBLE_EQ(out(0, 0), 2.0);
  EXPECT_DOUBLE_EQ(out(1, 0), -2.0);
  norm.set_frozen(true);
  norm.update(random_batch(2, 50, -100.0, 5));
  EXPECT_DOUBLE_EQ(norm.stats().count(), 1000.0);
  ObservationNormalizer off(2, false);
  off.update(batch);
  off.normalize(far, out);
  EXPECT_EQ(out, far);
}

TEST(RewardScaler, DividesByTheStdOfTheDiscountedReturn) {
  RewardScaler scaler(2, 0.5, true, 0.0);
  Vector r(2), done(2);
  // Step 1: G = [1, 3]; var = 1 -> scaled = [1, 3].
  r << 1.0, 3.0;
  done << 0.0, 1.0;
  scaler.scale(r, done);
  EXPECT_NEAR(r(0), 1.0, 1e-12);
  EXPECT_NEAR(r(1), 3.0, 1e-12);
  // Env 1 ended, so its G restarts. Step 2: G = [0.5 + 2, 0 + 2] = [2.5, 2].
  // Samples so far {1, 3, 2.5, 2}: mean 2.125, var = (1.265625 + 0.765625 + 0.140625 + 0.015625) /
  // 4
  r << 2.0, 2.0;
  done << 0.0, 0.0;
  scaler.scale(r, done);
  const double var = (1.265625 + 0.765625 + 0.140625 + 0.015625) / 4.0;
  EXPECT_NEAR(r(0), 2.0 / std::sqrt(var), 1e-12);
  EXPECT_NEAR(scaler.discounted_returns()(0), 2.5, 1e-12);
  EXPECT_NEAR(scaler.discounted_returns()(1), 2.0, 1e-12);
  RewardScaler off(2, 0.5, false);
  r << 7.0, -7.0;
  off.scale(r, done);
  EXPECT_EQ(r(0), 7.0);
  Vector three = Vector::Zero(3);
  EXPECT_THROW(scaler.scale(three, three), std::invalid_argument);
}
