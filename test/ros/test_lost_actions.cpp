// The trainer sends a step's actions again when the simulator republishes that step (the
// answer was lost), and only then: a late copy of an older step gets nothing, nor do copies
// of a step that arrived while it was being answered (a long step: the update). The policy
// node, evaluating in closed loop, sends a lost answer again too. The test node is the
// simulator of both, so that it can lose an answer on purpose (see lost_actions.test).

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "ppos/EnvAction.h"
#include "ppos/EnvInfo.h"
#include "ppos/EnvObservation.h"
#include "ppos/core/checkpoint.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ros_test_support.hpp"

using ppos::test::spin_until;

namespace {

constexpr std::uint64_t kSession = 0x5eed;

std::vector<ppos::EnvAction> g_actions, g_policy_actions;

void on_action(const ppos::EnvAction::ConstPtr& msg) {
  g_actions.push_back(*msg);
}

void on_policy_action(const ppos::EnvAction::ConstPtr& msg) {
  g_policy_actions.push_back(*msg);
}

/// One environment of InvertedPendulum, stepped by the test as a simulator would.
class FakeSimulator {
 public:
  explicit FakeSimulator(std::string ns = "fake_sim")
      : ns_(std::move(ns)), task_(ppos::envs::make_task("InvertedPendulum")) {
    task_->seed(3);
    obs_.resize(static_cast<std::size_t>(task_->obs_dim()));
    task_->reset(obs_.data());
  }

  bool on_env_info(ppos::EnvInfo::Request&, ppos::EnvInfo::Response& res) {
    res.task = "InvertedPendulum";
    res.obs_dim = static_cast<std::uint32_t>(task_->obs_dim());
    res.act_dim = static_cast<std::uint32_t>(task_->act_dim());
    res.action_low = task_->action_low();
    res.action_high = task_->action_high();
    res.dt = task_->dt();
    res.num_envs = 1;
    res.reward_term_names = task_->reward_term_names();
    res.mode = "lockstep";
    res.session = kSession;
    res.step = step_;
    res.node = ros::this_node::getName();
    res.observations_topic = ros::names::resolve(ns_ + "/observations");
    res.actions_topic = ros::names::resolve(ns_ + "/actions");
    res.success = true;
    return true;
  }

  /// The observation of step `step_` (the first: a reset).
  ppos::EnvObservation observation() const {
    ppos::EnvObservation m;
    m.header.stamp = ros::Time::now();
    m.session = kSession;
    m.step = step_;
    m.is_reset = step_ == 0;
    m.task = "InvertedPendulum";
    m.num_envs = 1;
    m.obs_dim = static_cast<std::uint32_t>(task_->obs_dim());
    m.observations = obs_;
    m.reward_term_names = task_->reward_term_names();
    if (!m.is_reset) {
      m.rewards = {reward_};
      m.reward_terms = terms_;
      m.terminated = {static_cast<std::uint8_t>(terminated_)};
      m.truncated = {static_cast<std::uint8_t>(truncated_)};
      m.final_observations = final_;
    }
    return m;
  }

  /// Applies `a` (answering the current step) and moves to the next one.
  void step(const ppos::EnvAction& a) {
    const ppos::envs::StepOutcome out =
        task_->step(a.actions.data(), static_cast<int>(a.actions.size()), obs_.data());
    reward_ = out.reward;
    terminated_ = out.terminated;
    truncated_ = out.truncated;
    terms_.assign(task_->reward_terms().begin(), task_->reward_terms().end());
    final_ = obs_;
    if (out.terminated || out.truncated) task_->reset(obs_.data());
    ++step_;
  }

  std::uint64_t current_step() const { return step_; }
  const ppos::envs::Task& task() const { return *task_; }

 private:
  std::string ns_;
  std::unique_ptr<ppos::envs::Task> task_;
  std::vector<double> obs_;
  std::vector<double> final_;  // the last step's observation, before a reset
  std::vector<double> terms_;
  double reward_ = 0.0;
  bool terminated_ = false, truncated_ = false;
  std::uint64_t step_ = 0;
};

/// The actions received so far for `step`.
int answers_of(std::uint64_t step, const std::vector<ppos::EnvAction>& actions = g_actions) {
  int n = 0;
  for (const ppos::EnvAction& a : actions) n += a.session == kSession && a.step == step;
  return n;
}

/// The simulator of the tests, its topics up (the first test connects them).
struct Fixture {
  ros::NodeHandle nh;
  FakeSimulator sim;
  ros::ServiceServer info =
      nh.advertiseService("fake_sim/env_info", &FakeSimulator::on_env_info, &sim);
  ros::Publisher observations = nh.advertise<ppos::EnvObservation>("fake_sim/observations", 300);
  ros::Subscriber actions = nh.subscribe("fake_sim/actions", 1000, on_action);
};
Fixture* g_fixture = nullptr;

}  // namespace

TEST(LostActions, ARepublishedStepIsAnsweredAgainAndALateCopyIsNot) {
  g_fixture = new Fixture;
  FakeSimulator& sim = g_fixture->sim;
  ros::Publisher& observations = g_fixture->observations;
  ros::Subscriber& actions = g_fixture->actions;
  ASSERT_TRUE(spin_until(
      [&] { return observations.getNumSubscribers() > 0 && actions.getNumPublishers() > 0; }, 60.0))
      << "the trainer did not connect to fake_sim";

  // Step 0: answered once; the answer is "lost" (not applied) and the step republished.
  const ppos::EnvObservation first = sim.observation();
  observations.publish(first);
  ASSERT_TRUE(spin_until([] { return answers_of(0) >= 1; }, 30.0)) << "step 0 was not answered";
  const std::vector<double> answer = g_actions.back().actions;
  observations.publish(first);
  ASSERT_TRUE(spin_until([] { return answers_of(0) >= 2; }, 30.0))
      << "the republished step 0 was not answered again";
  EXPECT_EQ(g_actions.back().actions, answer) << "the second answer is not the first one";

  // The stream goes on from there: steps 1 and 2 are answered once each.
  sim.step(g_actions.back());
  observations.publish(sim.observation());
  ASSERT_TRUE(spin_until([] { return answers_of(1) == 1; }, 30.0)) << "step 1 was not answered";
  // A late copy of step 0 now is not the step the simulator waits on: no answer. Step 2, sent
  // after it on the same connection, is answered after anything the copy would have caused.
  observations.publish(first);
  sim.step(g_actions.back());
  observations.publish(sim.observation());
  ASSERT_TRUE(spin_until([] { return answers_of(2) == 1; }, 30.0)) << "step 2 was not answered";
  EXPECT_EQ(answers_of(0), 2);
  EXPECT_EQ(answers_of(1), 1);
}

// The step that completes the rollout (the 256th of this one environment) updates: a long step.
// Copies of it that the simulator publishes meanwhile arrive before the answer goes out: they
// are late, not lost answers, and sending the answer again for each would only be refused as
// stale by a simulator that has moved on. A copy that comes after the answer is a lost one.
TEST(LostActions, CopiesOfAStepReceivedBeforeItsAnswerWentOutAreNotAnsweredAgain) {
  ASSERT_NE(g_fixture, nullptr) << "the first test did not run";
  FakeSimulator& sim = g_fixture->sim;
  ros::Publisher& observations = g_fixture->observations;
  constexpr std::uint64_t kUpdateStep = 256;  // rollout_steps x 1 environment
  while (sim.current_step() + 1 < kUpdateStep) {
    sim.step(g_actions.back());
    const std::uint64_t step = sim.current_step();
    observations.publish(sim.observation());
    ASSERT_TRUE(spin_until([step] { return answers_of(step) >= 1; }, 30.0))
        << "step " << step << " was not answered";
  }
  sim.step(g_actions.back());
  ASSERT_EQ(sim.current_step(), kUpdateStep);
  const ppos::EnvObservation update_step = sim.observation();
  observations.publish(update_step);
  for (int k = 0; k < 3; ++k) observations.publish(update_step);  // while it updates
  ASSERT_TRUE(spin_until([] { return answers_of(kUpdateStep) >= 1; }, 60.0))
      << "the update step was not answered";
  spin_until([] { return false; }, 2.0);  // anything the copies would have caused
  EXPECT_EQ(answers_of(kUpdateStep), 1) << "copies received before the answer were answered";
  observations.publish(update_step);  // now after the answer: it was lost
  EXPECT_TRUE(spin_until([] { return answers_of(kUpdateStep) >= 2; }, 30.0))
      << "a copy received after the answer was not answered again";
}

// ppos_policy evaluating in closed loop sends a lost answer again too, so that an action lost
// before its connection is up does not stall the evaluation for ever.
TEST(LostActions, ThePolicyNodeSendsALostAnswerAgain) {
  ros::NodeHandle nh;
  FakeSimulator sim("fake_policy_sim");
  // The policy node waits for its checkpoint (wait_for_checkpoint): an untrained learner.
  std::string checkpoint;
  ros::NodeHandle("~").getParam("policy_checkpoint", checkpoint);
  const ppos::envs::Task& t = sim.task();
  ppos::core::PpoConfig config;
  config.num_envs = 1;
  ppos::core::save_checkpoint(
      checkpoint,
      ppos::core::PpoAgent(
          config, t.obs_dim(), t.act_dim(),
          Eigen::Map<const ppos::core::Vector>(t.action_low().data(), t.act_dim()),
          Eigen::Map<const ppos::core::Vector>(t.action_high().data(), t.act_dim())),
      {{"task", "InvertedPendulum"}});
  ros::ServiceServer info =
      nh.advertiseService("fake_policy_sim/env_info", &FakeSimulator::on_env_info, &sim);
  ros::Publisher observations =
      nh.advertise<ppos::EnvObservation>("fake_policy_sim/observations", 16);
  ros::Subscriber actions = nh.subscribe("fake_policy_sim/actions", 100, on_policy_action);
  ASSERT_TRUE(spin_until(
      [&] { return observations.getNumSubscribers() > 0 && actions.getNumPublishers() > 0; }, 60.0))
      << "the policy node did not connect to fake_policy_sim";
  const ppos::EnvObservation first = sim.observation();
  observations.publish(first);
  ASSERT_TRUE(spin_until([] { return answers_of(0, g_policy_actions) >= 1; }, 30.0))
      << "step 0 was not answered";
  observations.publish(first);  // the answer was "lost": the simulator republishes the step
  EXPECT_TRUE(spin_until([] { return answers_of(0, g_policy_actions) >= 2; }, 30.0))
      << "the policy node did not answer the republished step again";
  std::remove(checkpoint.c_str());
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_lost_actions");
  ros::NodeHandle nh;
  const int status = RUN_ALL_TESTS();
  delete g_fixture;
  return status;
}
