#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/linear_quadratic_regulator.hpp"

using namespace ppos::core;

namespace {
PpoAgent trained_tanh_agent() {
  PpoConfig c;
  c.num_envs = 2;
  c.rollout_steps = 32;
  c.repeat = 2;
  c.minibatch_size = 32;
  c.actor_hidden = {64, 64};  // rows in blocks of 12, 4 and single ones in the products
  c.critic_hidden = {8};
  c.activation = Activation::kTanh;
  c.total_steps = 1024;
  c.seed = 3;
  PpoAgent agent(c, 2, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0));
  train_on_lqr(agent, 128);
  return agent;
}
}  // namespace

TEST(DeterministicPolicy, ABatchGivesEveryObservationTheBitsOfItsOwnCall) {
  DeterministicPolicy policy(trained_tanh_agent());
  for (int count : {1, 3, 4, 10}) {  // whole blocks of 4 columns and the rest
    std::vector<double> obs(static_cast<std::size_t>(2 * count));
    for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = std::sin(1.7 * static_cast<double>(i));
    std::vector<double> batch(static_cast<std::size_t>(count));
    policy.act_batch(obs.data(), count, batch.data());
    for (int j = 0; j < count; ++j) {
      double one = 0.0;
      policy.act(obs.data() + 2 * j, 2, &one);
      EXPECT_EQ(batch[static_cast<std::size_t>(j)], one) << "observation " << j << " of " << count;
    }
  }
}

TEST(DeterministicPolicy, ABatchWithABadValueNamesItAndWritesNothing) {
  DeterministicPolicy policy(trained_tanh_agent());
  std::vector<double> obs{0.1, 0.2, 0.3, std::nan(""), 0.5, 0.6};
  std::vector<double> actions(3, 7.0);
  try {
    policy.act_batch(obs.data(), 3, actions.data());
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("observation 1, value [1]"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(actions, std::vector<double>(3, 7.0));
}
