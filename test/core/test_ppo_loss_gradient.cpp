// Finite-difference checks of the gradient of the whole PPO loss (policy surrogate, value
// loss, entropy bonus) with respect to every parameter of the actor, the log std and the
// critic, for each clipping method.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <tuple>

#include "ppos/core/ppo_loss.hpp"

using namespace ppos::core;

namespace {

struct Problem {
  GaussianPolicy policy;
  Mlp critic;
  Minibatch batch;
};

Problem make_problem(Activation activation, std::uint64_t seed) {
  const int obs_dim = 4, act_dim = 3, n = 24;
  Rng rng(seed);
  Mlp actor(obs_dim, {6}, act_dim, activation);
  actor.init_orthogonal(rng, {1.4, 0.5});
  Mlp critic(obs_dim, {5, 3}, 1, activation);
  critic.init_orthogonal(rng, {1.4, 1.4, 1.0});
  for (int i = 0; i < critic.num_params(); ++i) critic.params()(i) += 0.05 * rng.normal();
  for (int i = 0; i < actor.num_params(); ++i) actor.params()(i) += 0.05 * rng.normal();
  Problem p{GaussianPolicy(std::move(actor), -0.3), std::move(critic), {}};
  p.policy.log_std() << -0.3, 0.1, -0.6;
  Minibatch& b = p.batch;
  b.obs.resize(obs_dim, n);
  b.actions.resize(act_dim, n);
  for (int k = 0; k < b.obs.size(); ++k) b.obs(k) = rng.normal();
  Matrix mean;
  MlpCache cache;
  p.policy.mean(b.obs, mean, cache);
  p.policy.sample(mean, rng, b.actions);
  Vector lp;
  p.policy.log_prob(mean, b.actions, lp);
  // Old log-probs offset so that ratios spread over [0.55, 1.8]: samples on both sides of
  // the clip range exercise every branch of every clipping function.
  b.old_log_prob.resize(n);
  b.advantages.resize(n);
  b.returns.resize(n);
  b.old_values.resize(n);
  for (int k = 0; k < n; ++k) {
    b.old_log_prob(k) = lp(k) - std::log(0.55 + 1.25 * (k + 0.5) / n);
    b.advantages(k) = (k % 2 ? 1.0 : -1.0) * (0.2 + rng.uniform());
    b.returns(k) = rng.normal();
    b.old_values(k) = b.returns(k) + 0.5 * rng.normal();
  }
  return p;
}

double total_loss(const Problem& p, const LossSettings& s) {
  LossWorkspace ws;
  return ppo_loss(p.policy, p.critic, s, p.batch, nullptr, ws).total;
}

void expect_gradient(const Vector& analytic, Vector& params, const std::function<double()>& loss,
                     const char* what) {
  const double h = 1e-6;
  for (int i = 0; i < params.size(); ++i) {
    const double saved = params(i);
    params(i) = saved + h;
    const double up = loss();
    params(i) = saved - h;
    const double down = loss();
    params(i) = saved;
    const double fd = (up - down) / (2 * h);
    EXPECT_NEAR(analytic(i), fd, 2e-7 + 1e-5 * std::abs(fd)) << what << " parameter " << i;
  }
}

}  // namespace

class PpoLossGradient : public ::testing::TestWithParam<std::tuple<ClipMethod, Activation, bool>> {
};

TEST_P(PpoLossGradient, MatchesFiniteDifferencesForEveryParameter) {
  const auto [method, activation, value_clip] = GetParam();
  Problem p = make_problem(activation, 17 + static_cast<int>(method));
  LossSettings s;
  s.clip = {method, 0.2, 0.3};
  s.vf_coef = 0.5;
  s.ent_coef = 0.01;
  s.value_clip = value_clip;
  LossWorkspace ws;
  LossGradients g;
  const LossTerms terms = ppo_loss(p.policy, p.critic, s, p.batch, &g, ws);
  ASSERT_GT(terms.clip_fraction, 0.2);  // the batch really straddles the clip range
  ASSERT_LT(terms.clip_fraction, 0.9);
  const auto loss = [&] { return total_loss(p, s); };
  expect_gradient(g.actor, p.policy.mean_net().params(), loss, "actor");
  expect_gradient(g.log_std, p.policy.log_std(), loss, "log_std");
  expect_gradient(g.critic, p.critic.params(), loss, "critic");
}

INSTANTIATE_TEST_SUITE_P(
    AllMethods, PpoLossGradient,
    ::testing::Combine(::testing::Values(ClipMethod::kPpo, ClipMethod::kPporb, ClipMethod::kPpos),
                       ::testing::Values(Activation::kRelu, Activation::kTanh), ::testing::Bool()));

TEST(PpoLoss, TermsHaveTheirDefinitions) {
  Problem p = make_problem(Activation::kTanh, 5);
  LossSettings s;
  s.clip = {ClipMethod::kPpo, 0.2, 0.0};
  s.vf_coef = 0.25;
  s.ent_coef = 0.1;
  LossWorkspace ws;
  const LossTerms t = ppo_loss(p.policy, p.critic, s, p.batch, nullptr, ws);
  EXPECT_NEAR(t.total, t.policy_loss + 0.25 * t.value_loss - 0.1 * t.entropy, 1e-12);
  EXPECT_DOUBLE_EQ(t.entropy, p.policy.entropy());
  // Ratios were built as 0.55 + 1.25 (k + 0.5) / n: the largest deviation is known.
  EXPECT_NEAR(t.max_ratio_deviation, 0.55 + 1.25 * 23.5 / 24 - 1.0, 1e-9);
  Minibatch empty;
  EXPECT_THROW(ppo_loss(p.policy, p.critic, s, empty, nullptr, ws), std::invalid_argument);
}

namespace {

// A one-sample minibatch whose critic is the constant `value` (a linear critic of a zero
// observation: V = its bias, params(1)), so that d total / d params(1) is d total / dV.
struct ValueSample {
  GaussianPolicy policy{Mlp(1, {}, 1, Activation::kTanh), 0.0};
  Mlp critic{1, {}, 1, Activation::kTanh};
  Minibatch batch;

  ValueSample(double value, double old_value, double target) {
    policy.mean_net().params().setZero();
    critic.params() << 0.0, value;
    batch.obs = Matrix::Zero(1, 1);
    batch.actions = Matrix::Zero(1, 1);
    batch.old_log_prob = Vector::Zero(1);
    batch.advantages = Vector::Zero(1);
    batch.returns = Vector::Constant(1, target);
    batch.old_values = Vector::Constant(1, old_value);
  }
};

LossSettings value_clip_settings() {
  LossSettings s;
  s.clip = {ClipMethod::kPpo, 0.2, 0.0};
  s.vf_coef = 0.25;
  s.value_clip = true;
  return s;
}

double value_gradient(ValueSample& sample, const LossSettings& s) {
  LossWorkspace ws;
  LossGradients g;
  ppo_loss(sample.policy, sample.critic, s, sample.batch, &g, ws);
  return g.critic(1);
}

}  // namespace

// V_old + (V - V_old) rounds to one ulp above V here, so comparing the "clipped" error with the
// unclipped one picked the clipped branch (no gradient) although the clamp is inactive.
TEST(PpoLoss, ValueClipKeepsTheGradientOfAnInRangeSampleThatRoundsAwayFromV) {
  const double v = 0.02511552264348397, v_old = 0.14772205318885084, r = 0.49869673179092056;
  ASSERT_NE(v_old + (v - v_old), v);  // the rounding the sample was chosen for
  ValueSample sample(v, v_old, r);
  EXPECT_DOUBLE_EQ(value_gradient(sample, value_clip_settings()), -0.2367906045737183);
}

// Many in-range samples (|V - V_old| < eps) with V in [0, 2], around 1: the value gradient is
// always vf_coef * 2 (V - R), and it matches a central finite difference of the loss. (Where V
// and V_old are within a factor 2 of each other V - V_old is exact and nothing rounds; below
// V = 0.4 or so it may.)
TEST(PpoLoss, ValueClipGradientOfInRangeSamplesMatchesFiniteDifferences) {
  const LossSettings s = value_clip_settings();
  Rng rng(2024);
  const double h = 1e-7;
  int checked = 0, rounded = 0;
  // V and V_old are drawn independently and kept when in range. No sum of products, which a
  // compiler may or may not contract into an FMA, so the same samples in every build; and off
  // the uniform's grid of multiples of 2^-53 (on it V - V_old would always be exact): u * u is
  // one rounded product, and puts half the samples below 0.4, where V - V_old may round.
  for (int k = 0; k < 400000 && checked < 20000; ++k) {
    const double u = rng.uniform(), w = rng.uniform();
    const double v = 2.0 * (u * u);
    const double v_old = 2.0 * (w * w);
    if (std::abs(v - v_old) + h >= s.clip.eps) continue;  // the difference must stay in range
    const double r = v + rng.normal();
    ValueSample sample(v, v_old, r);
    const double analytic = value_gradient(sample, s);
    ASSERT_DOUBLE_EQ(analytic, s.vf_coef * 2.0 * (v - r))
        << "V = " << v << ", V_old = " << v_old << ", R = " << r;
    LossWorkspace ws;
    sample.critic.params()(1) = v + h;
    const double up = ppo_loss(sample.policy, sample.critic, s, sample.batch, nullptr, ws).total;
    sample.critic.params()(1) = v - h;
    const double down = ppo_loss(sample.policy, sample.critic, s, sample.batch, nullptr, ws).total;
    ASSERT_NEAR(analytic, (up - down) / (2.0 * h), 1e-6)
        << "V = " << v << ", V_old = " << v_old << ", R = " << r;
    ++checked;
    if (v_old + (v - v_old) != v) ++rounded;
  }
  EXPECT_GT(checked, 19000);
  EXPECT_GT(rounded, 100) << "of " << checked;  // the case of the bug is well represented
}

// Outside the range the clipped error is the larger one on the far side: no gradient there.
TEST(PpoLoss, ValueClipStopsTheGradientWhereTheClampIsActiveAndTheClippedErrorIsLarger) {
  const LossSettings s = value_clip_settings();
  ValueSample moved_towards_target(1.5, 1.0, 2.0);  // clipped error 0.8 > 0.5: clipped branch
  EXPECT_EQ(value_gradient(moved_towards_target, s), 0.0);
  ValueSample moved_away(0.5, 1.0, 2.0);  // clipped error 1.2 < 1.5: the unclipped one
  EXPECT_DOUBLE_EQ(value_gradient(moved_away, s), 0.25 * 2.0 * (0.5 - 2.0));
}
