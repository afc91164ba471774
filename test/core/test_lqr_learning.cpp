// The core alone (no simulator) solves a continuous-control problem whose optimum is known:
// the deterministic policy's return must come within 10% of the Riccati optimum's cost.

#include <gtest/gtest.h>

#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/linear_quadratic_regulator.hpp"

using namespace ppos::core;

class LqrLearning : public ::testing::TestWithParam<ClipMethod> {};

TEST_P(LqrLearning, ReachesTheOptimalCostWithinTenPercent) {
  PpoConfig c;
  c.method = GetParam();
  c.num_envs = 8;
  c.rollout_steps = 256;
  c.repeat = 10;
  c.minibatch_size = 128;
  c.actor_hidden = {64};
  c.critic_hidden = {64};
  c.total_steps = 200000;
  c.seed = 1;
  PpoAgent agent(c, 2, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0));
  const double optimum = LinearQuadraticRegulator(0).optimal_expected_return();
  const double untrained = evaluate_on_lqr(agent, 200, 99);
  train_on_lqr(agent, c.total_steps);
  const double learned = evaluate_on_lqr(agent, 200, 99);
  RecordProperty("optimal_return", std::to_string(optimum));
  RecordProperty("learned_return", std::to_string(learned));
  EXPECT_LT(untrained, 3.0 * optimum);  // the problem is not solved by the initial policy
  EXPECT_GT(learned, 1.10 * optimum) << "learned " << learned << ", optimum " << optimum;
}

INSTANTIATE_TEST_SUITE_P(AllMethods, LqrLearning,
                         ::testing::Values(ClipMethod::kPpo, ClipMethod::kPporb,
                                           ClipMethod::kPpos));
