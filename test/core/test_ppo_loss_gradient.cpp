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
