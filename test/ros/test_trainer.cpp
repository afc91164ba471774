// ppos_trainer and ppos_policy through ROS: actions and observations of a third node refused
// while the trainer trains, online learning to a stated return, the get_action service, and
// agreement between trainer and policy node.

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "ppos/EnvAction.h"
#include "ppos/EnvInfo.h"
#include "ppos/EnvObservation.h"
#include "ppos/Episode.h"
#include "ppos/GetAction.h"
#include "ppos/SaveCheckpoint.h"
#include "ppos/UpdateStats.h"
#include "ppos/core/rng.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ros_test_support.hpp"

using ppos::test::spin_until;

namespace {

long g_steps = 0;
long g_updates = 0;

void on_update(const ppos::UpdateStats::ConstPtr& msg) {
  g_steps = static_cast<long>(msg->env_steps);
  g_updates = static_cast<long>(msg->update);
}

/// Calls `service` over one persistent connection per service. ros::service::call opens and
/// closes a TCP connection per call, and the learning test makes thousands of calls: under load,
/// roscpp's client now and then sees the server close such a connection before it has read the
/// response, and the call fails although the server answered it.
std::map<std::string, ros::ServiceClient> g_clients;  // closed in main(), before ROS shuts down

bool query(const std::string& service, const std::vector<double>& obs,
           ppos::GetAction::Response& out) {
  ros::ServiceClient& client = g_clients[service];
  if (!client.isValid()) {
    client = ros::NodeHandle().serviceClient<ppos::GetAction>(service, /*persistent=*/true);
  }
  ppos::GetAction srv;
  srv.request.observation = obs;
  if (!client.call(srv)) return false;
  out = srv.response;
  return true;
}

/// `node`'s env_info; false when the call fails (the node is not up yet).
bool env_info(const std::string& node, ppos::EnvInfo::Response& out) {
  ppos::EnvInfo srv;
  if (!ros::service::call(node + "/env_info", srv)) return false;
  out = srv.response;
  return true;
}

/// Like spin_until, asking `done()` (which calls services) ten times a second only.
bool poll_until(const std::function<bool()>& done, double timeout) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  for (;;) {
    if (done()) return true;
    if (!ros::ok() || ros::WallTime::now() >= end) return false;
    spin_until([] { return false; }, 0.1);
  }
}

}  // namespace

// Defined first, so that it runs while the trainer trains. The test is the rogue node: it
// answers the simulator's observations with valid actions for the step it waits for, and
// publishes forged observations that would, taken, jump the trainer's stream ahead (stalling
// it) and end every episode with a return of 1e6.
TEST(LockstepSecurity, ActionsAndObservationsOfAnotherNodeAreRefusedAndCounted) {
  ros::NodeHandle nh;
  const std::string me = ros::this_node::getName();
  ppos::EnvInfo::Response sim;
  // The simulator's session belongs to the trainer once the trainer has answered it.
  ASSERT_TRUE(poll_until(
      [&] { return env_info("/ppos_sim", sim) && sim.peer == "/ppos_trainer" && sim.step > 10; },
      120.0))
      << "session answered by '" << sim.peer << "'";
  EXPECT_EQ(sim.node, "/ppos_sim");
  ppos::EnvInfo::Response trainer_before;
  ASSERT_TRUE(env_info("/ppos_trainer", trainer_before));
  EXPECT_EQ(trainer_before.node, "/ppos_trainer");
  EXPECT_EQ(trainer_before.peer, "/ppos_sim");

  std::vector<ppos::EnvObservation> seen;  // the simulator's, not the ones forged here
  std::vector<ppos::Episode> episodes;
  ros::Subscriber obs_sub = nh.subscribe<ppos::EnvObservation>(
      "/observations", 100, [&](const ros::MessageEvent<const ppos::EnvObservation>& event) {
        if (event.getPublisherName() != me) seen.push_back(*event.getConstMessage());
      });
  ros::Subscriber episode_sub = nh.subscribe<ppos::Episode>(
      "/ppos_trainer/episodes", 1000,
      [&](const ppos::Episode::ConstPtr& m) { episodes.push_back(*m); });
  ros::Publisher action_pub = nh.advertise<ppos::EnvAction>("/actions", 100);
  ros::Publisher obs_pub = nh.advertise<ppos::EnvObservation>("/observations", 10);
  ASSERT_TRUE(spin_until(
      [&] {
        return obs_sub.getNumPublishers() > 0 && episode_sub.getNumPublishers() > 0 &&
               action_pub.getNumSubscribers() > 0 && obs_pub.getNumSubscribers() > 1;
      },
      30.0));
  ppos::EnvInfo::Response sim_before;
  ASSERT_TRUE(env_info("/ppos_sim", sim_before));

  // Valid actions for the step the simulator waits for, as soon as it is published.
  const std::size_t rogue_actions = 50;
  std::size_t answered = 0;
  ASSERT_TRUE(spin_until(
      [&] {
        for (; answered < seen.size() && answered < rogue_actions; ++answered) {
          const ppos::EnvObservation& o = seen[answered];
          ppos::EnvAction a;
          a.session = o.session;
          a.step = o.step;
          a.num_envs = o.num_envs;
          a.act_dim = 1;
          a.actions.assign(o.num_envs, 0.5);
          action_pub.publish(a);
        }
        return answered >= rogue_actions;
      },
      60.0));

  // Forged observations of the simulator's session: one far ahead, then its next step with
  // every episode ending on a huge reward.
  ppos::EnvObservation forged = seen.back();
  forged.is_reset = false;
  forged.step += 100000;
  obs_pub.publish(forged);
  forged.step += 1;
  std::fill(forged.rewards.begin(), forged.rewards.end(), 1e6);
  std::fill(forged.terminated.begin(), forged.terminated.end(), 1);
  std::fill(forged.final_observations.begin(), forged.final_observations.end(), 0.0);
  obs_pub.publish(forged);

  // (EXPECT, not ASSERT: when they are not refused, the checks below say what they did.)
  ppos::EnvInfo::Response sim_after, trainer_after;
  EXPECT_TRUE(poll_until(
      [&] {
        return env_info("/ppos_sim", sim_after) && env_info("/ppos_trainer", trainer_after) &&
               sim_after.refused_foreign >= sim_before.refused_foreign + rogue_actions &&
               trainer_after.refused_foreign >= trainer_before.refused_foreign + 2;
      },
      30.0))
      << "simulator refused " << sim_after.refused_foreign - sim_before.refused_foreign
      << " foreign actions, trainer "
      << trainer_after.refused_foreign - trainer_before.refused_foreign << " foreign observations";
  EXPECT_EQ(sim_after.refused_foreign, sim_before.refused_foreign + rogue_actions);
  EXPECT_EQ(trainer_after.refused_foreign, trainer_before.refused_foreign + 2);
  // Every action of the trainer was applied: none refused as stale (a rogue action applied
  // first would have made the trainer's stale) and training goes on past the forged steps.
  EXPECT_EQ(sim_after.refused_stale, sim_before.refused_stale);
  EXPECT_EQ(sim_after.refused_invalid, sim_before.refused_invalid);
  EXPECT_EQ(sim_after.peer, "/ppos_trainer");
  const std::uint64_t step = sim_after.step;
  ppos::EnvInfo::Response later;
  EXPECT_TRUE(
      poll_until([&] { return env_info("/ppos_sim", later) && later.step > step + 100; }, 30.0))
      << "the simulator stopped at step " << step;
  for (const ppos::Episode& e : episodes) {
    EXPECT_LT(e.episode_return, 1e5) << "a forged episode was published (env " << e.env << ")";
  }
}

namespace {

class TrainerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ros::NodeHandle nh;
    static ros::Subscriber sub = nh.subscribe("/ppos_trainer/updates", 100, on_update);
    ros::NodeHandle("~").param("budget", budget_, 60000);
    // Training runs in the nodes; the test waits for the whole budget.
    ASSERT_TRUE(spin_until([] { return g_steps >= budget_; }, 500.0))
        << "training stopped at " << g_steps;
  }
  static int budget_;
};
int TrainerTest::budget_ = 0;

}  // namespace

TEST_F(TrainerTest, LearnsInvertedPendulumWithinTheBudget) {
  EXPECT_EQ(g_steps, budget_);
  // Deterministic episodes on fresh environments, each action asked of the trainer.
  auto task = ppos::envs::make_task("InvertedPendulum");
  std::vector<double> obs(4);
  double total = 0.0;
  const int episodes = 5;
  for (int e = 0; e < episodes; ++e) {
    task->seed(1000 + e);
    task->reset(obs.data());
    double episode_return = 0.0;
    for (bool done = false; !done;) {
      ppos::GetAction::Response r;
      ASSERT_TRUE(query("/ppos_trainer/get_action", obs, r));
      ASSERT_TRUE(r.success) << r.message;
      const ppos::envs::StepOutcome out =
          task->step(r.action.data(), static_cast<int>(r.action.size()), obs.data());
      episode_return += out.reward;
      done = out.terminated || out.truncated;
    }
    total += episode_return;
  }
  const double mean = total / episodes;
  RecordProperty("mean_return", std::to_string(mean));
  EXPECT_GE(mean, 950.0) << "after " << g_steps << " steps";
}

TEST_F(TrainerTest, GetActionIsDeterministicAndRefusesBadObservations) {
  const std::vector<double> obs{0.01, -0.02, 0.1, 0.0};
  ppos::GetAction::Response a, b;
  ASSERT_TRUE(query("/ppos_trainer/get_action", obs, a));
  ASSERT_TRUE(query("/ppos_trainer/get_action", obs, b));
  ASSERT_TRUE(a.success);
  ASSERT_EQ(a.action.size(), 1u);
  EXPECT_EQ(a.action, b.action);
  EXPECT_LE(std::abs(a.action[0]), 3.0);  // InvertedPendulum's control range

  ppos::GetAction::Response bad;
  ASSERT_TRUE(query("/ppos_trainer/get_action", {0.1, 0.2, 0.3}, bad));
  EXPECT_FALSE(bad.success);
  EXPECT_NE(bad.message.find("expected 4"), std::string::npos) << bad.message;
  ASSERT_TRUE(query("/ppos_trainer/get_action", {0.1, std::nan(""), 0.3, 0.0}, bad));
  EXPECT_FALSE(bad.success);
  EXPECT_NE(bad.message.find("not finite"), std::string::npos) << bad.message;
}

TEST_F(TrainerTest, PolicyNodeServingTheCheckpointGivesTheSameActions) {
  std::string served;
  ASSERT_TRUE(ros::NodeHandle("~").getParam("served", served));
  std::remove(served.c_str());
  ppos::SaveCheckpoint save;
  save.request.path = served;
  ASSERT_TRUE(ros::service::call("/ppos_trainer/save_checkpoint", save));
  ASSERT_TRUE(save.response.success) << save.response.message;
  EXPECT_EQ(save.response.path, served);
  ASSERT_TRUE(ros::service::waitForService("/ppos_policy/get_action", ros::Duration(60.0)));
  ppos::core::Rng rng(4);
  for (int k = 0; k < 20; ++k) {
    std::vector<double> obs(4);
    for (double& x : obs) x = 0.3 * rng.normal();
    ppos::GetAction::Response from_trainer, from_policy;
    ASSERT_TRUE(query("/ppos_trainer/get_action", obs, from_trainer));
    ASSERT_TRUE(query("/ppos_policy/get_action", obs, from_policy));
    ASSERT_TRUE(from_trainer.success && from_policy.success);
    EXPECT_EQ(from_trainer.action, from_policy.action);
  }
  ppos::GetAction::Response bad;
  ASSERT_TRUE(query("/ppos_policy/get_action", {1.0}, bad));
  EXPECT_FALSE(bad.success);
  std::remove(served.c_str());
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_trainer");
  ros::NodeHandle keep_alive;
  const int status = RUN_ALL_TESTS();
  g_clients.clear();
  return status;
}
