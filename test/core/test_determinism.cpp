#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "ppos/core/checkpoint.hpp"
#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/linear_quadratic_regulator.hpp"

using namespace ppos::core;

namespace {
PpoConfig config_with_seed(std::uint64_t seed, ClipMethod method) {
  PpoConfig c;
  c.method = method;
  c.num_envs = 4;
  c.rollout_steps = 64;
  c.repeat = 3;
  c.minibatch_size = 64;
  c.actor_hidden = {32};
  c.critic_hidden = {32};
  c.total_steps = 4096;
  c.seed = seed;
  return c;
}

PpoAgent make(std::uint64_t seed, ClipMethod method = ClipMethod::kPpos) {
  return PpoAgent(config_with_seed(seed, method), 2, 1, Vector::Constant(1, -5.0),
                  Vector::Constant(1, 5.0));
}
}  // namespace

class Determinism : public ::testing::TestWithParam<ClipMethod> {};

TEST_P(Determinism, SameSeedGivesBitIdenticalUpdates) {
  PpoAgent a = make(3, GetParam()), b = make(3, GetParam());
  std::vector<UpdateStats> sa, sb;
  train_on_lqr(a, 2048, [&](const UpdateStats& s, double) { sa.push_back(s); });
  train_on_lqr(b, 2048, [&](const UpdateStats& s, double) { sb.push_back(s); });
  ASSERT_EQ(sa.size(), 8u);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t k = 0; k < sa.size(); ++k) {
    EXPECT_EQ(sa[k].policy_loss, sb[k].policy_loss);
    EXPECT_EQ(sa[k].value_loss, sb[k].value_loss);
    EXPECT_EQ(sa[k].approx_kl, sb[k].approx_kl);
    EXPECT_EQ(sa[k].max_ratio_deviation, sb[k].max_ratio_deviation);
  }
  EXPECT_EQ(a.policy().mean_net().params(), b.policy().mean_net().params());
  EXPECT_EQ(a.critic().params(), b.critic().params());
  EXPECT_EQ(a.policy().log_std(), b.policy().log_std());
}

INSTANTIATE_TEST_SUITE_P(AllMethods, Determinism,
                         ::testing::Values(ClipMethod::kPpo, ClipMethod::kPporb,
                                           ClipMethod::kPpos));

TEST(Determinism, DifferentSeedsGiveDifferentRuns) {
  PpoAgent a = make(3), b = make(4);
  EXPECT_NE(a.policy().mean_net().params(), b.policy().mean_net().params());
  train_on_lqr(a, 1024);
  train_on_lqr(b, 1024);
  EXPECT_NE(a.critic().params(), b.critic().params());
}

TEST(Determinism, ResumingFromACheckpointContinuesTheSameRun) {
  // One file per process: test suites of several checkouts run at once on a shared machine.
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("ppos_resume_test_" + std::to_string(::getpid()) + ".ckpt"))
                               .string();
  PpoAgent uninterrupted = make(9);
  train_on_lqr(uninterrupted, 1024);  // stops right after an update (rollouts of 256 steps)
  save_checkpoint(path, uninterrupted);
  PpoAgent resumed = load_checkpoint(path).agent;
  std::filesystem::remove(path);
  EXPECT_EQ(resumed.env_steps(), 1024);
  EXPECT_EQ(resumed.updates(), 4);
  train_on_lqr(uninterrupted, 2048);
  train_on_lqr(resumed, 2048);
  EXPECT_EQ(uninterrupted.updates(), 8);
  EXPECT_EQ(resumed.policy().mean_net().params(), uninterrupted.policy().mean_net().params());
  EXPECT_EQ(resumed.critic().params(), uninterrupted.critic().params());
  EXPECT_EQ(resumed.learning_rate(), uninterrupted.learning_rate());
}

// A gradient-step budget: the counter and the learning-rate schedule survive the checkpoint
// (the counter is Adam's step count, stored by every format version).
TEST(Determinism, ResumingAGradientStepBudgetKeepsItsCounterAndSchedule) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("ppos_resume_gradient_test_" + std::to_string(::getpid()) + ".ckpt"))
                               .string();
  PpoConfig c = config_with_seed(9, ClipMethod::kPpos);
  c.budget_unit = BudgetUnit::kGradientSteps;  // 4096 gradient steps; 12 per update
  ASSERT_EQ(c.total_updates(), 342);
  PpoAgent uninterrupted(c, 2, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0));
  train_on_lqr(uninterrupted, 1024);  // 4 updates of 256 samples, 3 passes of 4 minibatches
  EXPECT_EQ(uninterrupted.gradient_steps(), 48);
  EXPECT_EQ(uninterrupted.budget_used(), 48);
  EXPECT_EQ(uninterrupted.learning_rate(), linear_decay(c.learning_rate, 4, 342));
  save_checkpoint(path, uninterrupted);
  PpoAgent resumed = load_checkpoint(path).agent;
  std::filesystem::remove(path);
  EXPECT_EQ(resumed.config().budget_unit, BudgetUnit::kGradientSteps);
  EXPECT_EQ(resumed.gradient_steps(), 48);
  EXPECT_EQ(resumed.budget_used(), 48);
  EXPECT_FALSE(resumed.budget_spent());
  train_on_lqr(uninterrupted, 2048);
  train_on_lqr(resumed, 2048);
  EXPECT_EQ(resumed.gradient_steps(), 96);
  EXPECT_EQ(resumed.policy().mean_net().params(), uninterrupted.policy().mean_net().params());
  EXPECT_EQ(resumed.learning_rate(), uninterrupted.learning_rate());
}

TEST(PpoAgent, RefusesBadInputWithoutStoringIt) {
  PpoAgent agent = make(1);
  EXPECT_THROW(agent.act(0), std::logic_error);  // no reset yet
  Matrix obs = Matrix::Zero(2, 4);
  EXPECT_THROW(agent.reset(0, Matrix::Zero(3, 4)), std::invalid_argument);
  agent.reset(0, obs);
  agent.act(0);
  EXPECT_THROW(agent.act(0), std::logic_error);  // previous actions unanswered
  Vector r = Vector::Zero(4), flags = Vector::Zero(4);
  Matrix bad = obs;
  bad(1, 2) = std::nan("");
  EXPECT_THROW(agent.observe(0, r, flags, flags, bad, obs), std::invalid_argument);
  Vector bad_r = r;
  bad_r(0) = INFINITY;
  EXPECT_THROW(agent.observe(0, bad_r, flags, flags, obs, obs), std::invalid_argument);
  EXPECT_THROW(agent.observe(0, Vector::Zero(3), flags, flags, obs, obs), std::invalid_argument);
  EXPECT_EQ(agent.rollout_size(), 0);
  EXPECT_EQ(agent.env_steps(), 0);
  agent.observe(0, r, flags, flags, obs, obs);
  EXPECT_EQ(agent.rollout_size(), 1);
  EXPECT_EQ(agent.env_steps(), 4);
}

TEST(PpoAgent, ActionsStayWithinTheBounds) {
  PpoConfig c = config_with_seed(2, ClipMethod::kPpos);
  c.initial_log_std = 1.0;  // wide noise, many samples outside [-1, 1]
  Vector low(2), high(2);
  low << -0.4, 0.0;
  high << 0.4, 3.0;
  PpoAgent agent(c, 3, 2, low, high);
  agent.reset(0, Matrix::Random(3, 4));
  const Matrix& a = agent.act(0);
  for (int j = 0; j < a.cols(); ++j) {
    EXPECT_TRUE((a.col(j).array() >= low.array()).all());
    EXPECT_TRUE((a.col(j).array() <= high.array()).all());
  }
  DeterministicPolicy policy(agent);
  const std::vector<double> det = policy.act(std::vector<double>(3, 0.0));
  ASSERT_EQ(det.size(), 2u);
  for (int j = 0; j < 2; ++j) {
    EXPECT_GE(det[static_cast<std::size_t>(j)], low(j));
    EXPECT_LE(det[static_cast<std::size_t>(j)], high(j));
  }
  EXPECT_THROW(policy.act(std::vector<double>(2, 0.0)), std::invalid_argument);
}
