#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "ppos/core/online_trainer.hpp"
#include "ppos/core/rng.hpp"

using namespace ppos::core;

namespace {

constexpr int kEnvs = 3, kObs = 2, kAct = 1;

PpoConfig small_config() {
  PpoConfig c;
  c.num_envs = kEnvs;
  c.rollout_steps = 7;
  c.repeat = 1;
  c.minibatch_size = 7;
  c.actor_hidden = {8};
  c.critic_hidden = {8};
  c.total_steps = 100;  // not a multiple of rollout_steps * num_envs: the last rollout is short
  c.seed = 3;
  return c;
}

OnlineTrainer make_trainer(EpochSchedule schedule = {}) {
  return OnlineTrainer(
      PpoAgent(small_config(), kObs, kAct, Vector::Constant(1, -1.0), Vector::Constant(1, 1.0)),
      /*num_reward_terms=*/1, schedule);
}

/// A synthetic stream: env i ends an episode every 4 + i steps; rewards are known.
struct Stream {
  std::vector<double> obs = std::vector<double>(kEnvs * kObs, 0.0);
  std::vector<double> final_obs = obs;
  std::vector<double> rewards = std::vector<double>(kEnvs, 0.0);
  std::vector<double> terms = std::vector<double>(kEnvs, 0.0);
  std::vector<std::uint8_t> terminated = std::vector<std::uint8_t>(kEnvs, 0);
  std::vector<std::uint8_t> truncated = std::vector<std::uint8_t>(kEnvs, 0);
  Rng rng{11};
  long t = 0;

  EnvStepView reset_view() {
    EnvStepView v;
    v.is_reset = true;
    v.observations = obs.data();
    return v;
  }

  EnvStepView next() {
    ++t;
    for (int i = 0; i < kEnvs; ++i) {
      for (int k = 0; k < kObs; ++k) obs[i * kObs + k] = rng.normal();
      final_obs = obs;
      rewards[i] = 1.0 + i;
      terms[i] = 0.5 * rewards[i];
      const bool done = t % (4 + i) == 0;
      terminated[i] = done && i == 0;  // env 0 terminates, the others are truncated
      truncated[i] = done && i != 0;
    }
    EnvStepView v;
    v.observations = obs.data();
    v.rewards = rewards.data();
    v.terminated = terminated.data();
    v.truncated = truncated.data();
    v.final_observations = final_obs.data();
    v.reward_terms = terms.data();
    return v;
  }
};

}  // namespace

TEST(OnlineTrainer, PredictsExactlyTheStepsThatUpdate) {
  OnlineTrainer trainer = make_trainer();
  int updates = 0;
  Stream stream;
  ASSERT_NE(trainer.step(0, stream.reset_view()).actions, nullptr);
  int predicted = 0, steps = 0;
  long gradient_steps = 0;
  while (!trainer.finished()) {
    const bool predict = trainer.next_step_updates(0);
    const int before = updates;
    const StepOutcome& out = trainer.step(0, stream.next());
    if (out.update) {
      ++updates;
      gradient_steps += out.update->minibatches;
      EXPECT_EQ(out.update->gradient_steps, gradient_steps);
      EXPECT_EQ(trainer.agent().gradient_steps(), gradient_steps);
    }
    EXPECT_EQ(out.finished, out.actions == nullptr);
    ++steps;
    const bool long_step = updates != before || out.actions == nullptr;
    EXPECT_EQ(predict, long_step) << "at step " << steps;
    predicted += predict ? 1 : 0;
  }
  // 100 steps of 3 envs: 34 steps, rollouts of 7 end at steps 7, 14, 21, 28 and the budget at 34.
  EXPECT_EQ(steps, 34);
  EXPECT_EQ(updates, 5);
  EXPECT_EQ(predicted, 5);
  EXPECT_FALSE(trainer.next_step_updates(0));  // finished: nothing more to run
}

TEST(OnlineTrainer, ReportsEpisodesWithTheirReturnsAndLengths) {
  OnlineTrainer trainer = make_trainer();
  std::vector<EpisodeSummary> episodes;
  Stream stream;
  trainer.step(0, stream.reset_view());
  for (int k = 0; k < 12; ++k) {
    const StepOutcome& out = trainer.step(0, stream.next());
    episodes.insert(episodes.end(), out.begin(), out.end());
  }
  // Env 0 ends at steps 4, 8, 12; env 1 at 5, 10; env 2 at 6, 12.
  ASSERT_EQ(episodes.size(), 7u);
  EXPECT_EQ(trainer.episodes(), 7);
  for (const EpisodeSummary& e : episodes) {
    EXPECT_EQ(e.length, 4 + e.env);
    EXPECT_DOUBLE_EQ(e.episode_return, (1.0 + e.env) * e.length);
    ASSERT_EQ(e.reward_terms.size(), 1u);
    EXPECT_DOUBLE_EQ(e.reward_terms[0], 0.5 * e.episode_return);
    EXPECT_EQ(e.terminated, e.env == 0);
    EXPECT_GT(e.mean_entropy, -10.0);
  }
}

TEST(OnlineTrainer, SnapshotChangesWithEachUpdateAndStaysReadable) {
  OnlineTrainer trainer = make_trainer();
  Stream stream;
  trainer.step(0, stream.reset_view());
  const auto before = trainer.policy_snapshot();
  ASSERT_NE(before, nullptr);
  const std::vector<double> probe = {0.3, -0.7};
  const auto act = [&](const std::shared_ptr<const DeterministicPolicy>& p) {
    DeterministicPolicy copy = *p;  // act() uses scratch space: one copy per reader
    return copy.act(probe);
  };
  const std::vector<double> a0 = act(before);
  for (int k = 0; k < 7; ++k) trainer.step(0, stream.next());  // one rollout: one update
  const auto after = trainer.policy_snapshot();
  EXPECT_NE(after, before);
  EXPECT_NE(act(after), a0);
  EXPECT_EQ(act(before), a0);  // an old snapshot is untouched by the update
}

TEST(OnlineTrainer, RefusesAStepWithoutRewardsAndStoresNothing) {
  OnlineTrainer trainer = make_trainer();
  Stream stream;
  trainer.step(0, stream.reset_view());
  EnvStepView bad = stream.next();
  bad.rewards = nullptr;
  EXPECT_THROW(trainer.step(0, bad), std::invalid_argument);
  EXPECT_EQ(trainer.agent().rollout_size(), 0);
  EXPECT_EQ(trainer.agent().env_steps(), 0);
  EXPECT_NE(trainer.step(0, stream.next()).actions, nullptr);
  EXPECT_EQ(trainer.agent().rollout_size(), 1);
}

TEST(OnlineTrainer, SaysWhenEachEpochEndsAndPredictsIt) {
  // 100 steps of 3 envs in 4 epochs: they end at 25, 50, 75 and 100 steps, i.e. at the steps
  // whose count passes them: 27, 51, 75 and 102 (the budget's end).
  OnlineTrainer trainer = make_trainer(EpochSchedule{4, 0});
  Stream stream;
  trainer.step(0, stream.reset_view());
  std::vector<long> due_at, epochs;
  while (!trainer.finished()) {
    const bool predicted = trainer.next_step_ends_epoch(0);
    const StepOutcome& out = trainer.step(0, stream.next());
    if (out.evaluation_due) {
      EXPECT_TRUE(predicted) << "at " << trainer.agent().env_steps() << " steps";
      due_at.push_back(trainer.agent().env_steps());
      epochs.push_back(out.epoch);
    }
  }
  EXPECT_EQ(due_at, (std::vector<long>{27, 51, 75, 102}));
  EXPECT_EQ(epochs, (std::vector<long>{1, 2, 3, 4}));
  EXPECT_EQ(trainer.last_epoch(), 4);

  // Epochs of a fixed length in the budget's unit: 40 steps, so two of them in 100.
  OnlineTrainer fixed = make_trainer(EpochSchedule{0, 40});
  Stream again;
  fixed.step(0, again.reset_view());
  due_at.clear();
  while (!fixed.finished()) {
    if (fixed.step(0, again.next()).evaluation_due) due_at.push_back(fixed.agent().env_steps());
  }
  EXPECT_EQ(due_at, (std::vector<long>{42, 81}));
}

TEST(OnlineTrainer, AnOvershotBudgetEndsTheLastEpochNotOneBeyond) {
  const EpochSchedule four{4, 0};
  EXPECT_EQ(four.epoch_at(102, 100), 4);  // the short last rollout passes the budget
  EXPECT_EQ(four.epoch_at(250, 40), 4);   // one update of 250 gradient steps spends 40
  EXPECT_EQ((EpochSchedule{0, 30}.epoch_at(250, 100)), 3);
}

// The counters of item "budget_unit": gradient steps are the minibatch updates of every update so
// far; with budget_unit gradient_steps the run ends at the update that reaches the budget.
TEST(OnlineTrainer, CountsGradientStepsAndEndsAtTheUpdateThatReachesAGradientBudget) {
  PpoConfig c = small_config();
  c.minibatch_size = 5;  // 21 samples per rollout: 5 minibatches (5, 5, 5, 5, 1) per pass
  c.repeat = 2;          // 10 gradient steps per update
  c.budget_unit = BudgetUnit::kGradientSteps;
  c.total_steps = 35;  // reached in the 4th update (40 gradient steps): the whole update runs
  EXPECT_EQ(c.total_updates(), 4);
  OnlineTrainer trainer(
      PpoAgent(c, kObs, kAct, Vector::Constant(1, -1.0), Vector::Constant(1, 1.0)), 1);
  std::vector<UpdateStats> updates;
  Stream stream;
  trainer.step(0, stream.reset_view());
  int steps = 0, predicted = 0;
  while (!trainer.finished()) {
    ASSERT_FALSE(trainer.agent().budget_spent());
    const bool predict = trainer.next_step_updates(0);
    const std::size_t before = updates.size();
    const StepOutcome& out = trainer.step(0, stream.next());
    if (out.update) updates.push_back(*out.update);
    const Matrix* actions = out.actions;
    ++steps;
    EXPECT_EQ(predict, updates.size() != before || actions == nullptr) << "at step " << steps;
    predicted += predict ? 1 : 0;
  }
  ASSERT_EQ(updates.size(), 4u);
  EXPECT_EQ(steps, 28);  // 4 whole rollouts of 7 steps: no short last rollout
  EXPECT_EQ(predicted, 4);
  for (std::size_t k = 0; k < updates.size(); ++k) {
    EXPECT_EQ(updates[k].minibatches, 10);
    EXPECT_EQ(updates[k].gradient_steps, 10 * static_cast<long>(k + 1));
    EXPECT_EQ(updates[k].env_steps, 21 * static_cast<long>(k + 1));
  }
  EXPECT_EQ(trainer.agent().gradient_steps(), 40);
  EXPECT_EQ(trainer.agent().budget_used(), 40);
  EXPECT_TRUE(trainer.agent().budget_spent());
  EXPECT_EQ(trainer.agent().env_steps(), 84);
  // The learning rate decays over the 4 updates the budget allows: 0 after the last.
  EXPECT_DOUBLE_EQ(updates[1].learning_rate, c.learning_rate * 0.75);
  EXPECT_DOUBLE_EQ(trainer.agent().learning_rate(), 0.0);
}

TEST(OnlineTrainer, AnEnvironmentStepBudgetIsCountedInEnvironmentSteps) {
  OnlineTrainer trainer = make_trainer();  // 100 environment steps
  Stream stream;
  trainer.step(0, stream.reset_view());
  while (!trainer.finished()) trainer.step(0, stream.next());
  EXPECT_EQ(trainer.agent().budget_used(), trainer.agent().env_steps());
  EXPECT_EQ(trainer.agent().env_steps(), 102);
  // 4 full rollouts of 21 samples and the last of 18, one pass of minibatches of 7: 3 each.
  EXPECT_EQ(trainer.agent().gradient_steps(), 5 * 3);
}
