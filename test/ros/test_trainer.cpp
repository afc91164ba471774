// ppos_trainer and ppos_policy through ROS: online learning to a stated return, the
// get_action service, and agreement between trainer and policy node.

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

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
