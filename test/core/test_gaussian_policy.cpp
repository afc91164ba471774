#include <gtest/gtest.h>

#include <cmath>

#include "ppos/core/gaussian_policy.hpp"

using namespace ppos::core;

namespace {
constexpr double kLog2Pi = 1.8378770664093454835606594728112;

GaussianPolicy make_policy(int obs_dim, int act_dim, std::uint64_t seed) {
  Mlp net(obs_dim, {8}, act_dim, Activation::kTanh);
  Rng rng(seed);
  net.init_orthogonal(rng, {1.0, 1.0});
  GaussianPolicy policy(std::move(net), -0.5);
  for (int i = 0; i < act_dim; ++i) policy.log_std()(i) = -0.5 + 0.2 * i;
  return policy;
}
}  // namespace

TEST(GaussianPolicy, LogProbMatchesTheDensityFormula) {
  GaussianPolicy policy = make_policy(3, 2, 1);
  Matrix mean(2, 2), actions(2, 2);
  mean << 0.1, -1.0, 0.3, 2.0;
  actions << 0.5, -1.0, -0.2, 2.5;
  Vector lp;
  policy.log_prob(mean, actions, lp);
  for (int j = 0; j < 2; ++j) {
    double expected = 0.0;
    for (int i = 0; i < 2; ++i) {
      const double s = std::exp(policy.log_std()(i));
      const double z = (actions(i, j) - mean(i, j)) / s;
      expected += -0.5 * z * z - std::log(s) - 0.5 * kLog2Pi;
    }
    EXPECT_NEAR(lp(j), expected, 1e-12);
  }
}

TEST(GaussianPolicy, SamplesHaveTheRequestedMeanAndStd) {
  GaussianPolicy policy = make_policy(3, 2, 2);
  const int n = 40000;
  Matrix mean = Matrix::Zero(2, n);
  mean.row(0).setConstant(1.5);
  Matrix actions;
  Rng rng(5);
  policy.sample(mean, rng, actions);
  for (int i = 0; i < 2; ++i) {
    const double m = actions.row(i).mean();
    const double sd = std::sqrt((actions.row(i).array() - m).square().mean());
    const double expected_sd = std::exp(policy.log_std()(i));
    EXPECT_NEAR(m, mean(i, 0), 4.0 * expected_sd / std::sqrt(n));
    EXPECT_NEAR(sd, expected_sd, 0.02 * expected_sd);
  }
}

TEST(GaussianPolicy, EntropyEqualsMinusTheMeanLogProb) {
  GaussianPolicy policy = make_policy(3, 3, 3);
  EXPECT_NEAR(policy.entropy(), policy.log_std().sum() + 1.5 * (1.0 + kLog2Pi), 1e-12);
  const int n = 100000;
  Matrix mean = Matrix::Zero(3, n), actions;
  Rng rng(8);
  policy.sample(mean, rng, actions);
  Vector lp;
  policy.log_prob(mean, actions, lp);
  EXPECT_NEAR(-lp.mean(), policy.entropy(), 0.02);
}

TEST(GaussianPolicy, LogProbBackwardMatchesFiniteDifferences) {
  GaussianPolicy policy = make_policy(3, 2, 4);
  Rng rng(9);
  Matrix mean(2, 5), actions(2, 5);
  for (int k = 0; k < mean.size(); ++k) {
    mean(k) = rng.normal();
    actions(k) = rng.normal();
  }
  Vector weights(5);
  for (int k = 0; k < 5; ++k) weights(k) = rng.normal();
  const auto loss = [&](const GaussianPolicy& p, const Matrix& mu) {
    Vector lp;
    p.log_prob(mu, actions, lp);
    return lp.dot(weights);
  };
  Matrix d_mean;
  Vector d_log_std;
  policy.log_prob_backward(mean, actions, weights, d_mean, d_log_std);
  const double h = 1e-6;
  for (int k = 0; k < mean.size(); ++k) {
    Matrix plus = mean, minus = mean;
    plus(k) += h;
    minus(k) -= h;
    EXPECT_NEAR(d_mean(k), (loss(policy, plus) - loss(policy, minus)) / (2 * h), 1e-6);
  }
  for (int i = 0; i < 2; ++i) {
    GaussianPolicy plus = policy, minus = policy;
    plus.log_std()(i) += h;
    minus.log_std()(i) -= h;
    EXPECT_NEAR(d_log_std(i), (loss(plus, mean) - loss(minus, mean)) / (2 * h), 1e-6);
  }
}

TEST(GaussianPolicy, RejectsMismatchedShapes) {
  GaussianPolicy policy = make_policy(3, 2, 1);
  Vector lp;
  EXPECT_THROW(policy.log_prob(Matrix::Zero(3, 4), Matrix::Zero(3, 4), lp), std::invalid_argument);
  EXPECT_THROW(policy.log_prob(Matrix::Zero(2, 4), Matrix::Zero(2, 3), lp), std::invalid_argument);
}
