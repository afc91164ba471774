// The trainer's concurrency, through the real nodes (hung_sim.test, two_trainers.test): a
// simulator that never answers a service call stalls no other, and of two trainers answering
// one simulator, the one whose actions it does not take refuses the other's steps and says so.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>
#include <string>

#include "ppos/EnvInfo.h"
#include "ppos/Reset.h"
#include "ppos/UpdateStats.h"
#include "ros_test_support.hpp"

using ppos::test::spin_until;

namespace {

std::atomic<bool> g_release{false};
std::atomic<int> g_hung_calls{0};

/// A service that accepts the call and answers only when the test ends.
template <class Request, class Response>
bool never_answer(Request&, Response&) {
  ++g_hung_calls;
  while (!g_release && ros::ok()) ros::WallDuration(0.05).sleep();
  return false;
}

}  // namespace

TEST(HungSimulator, ASimulatorThatNeverAnswersStallsNoOther) {
  // hung_sim's services, on a thread of their own (their calls block it).
  ros::NodeHandle hung;
  ros::CallbackQueue queue;
  hung.setCallbackQueue(&queue);
  ros::AsyncSpinner spinner(4, &queue);
  spinner.start();
  ros::ServiceServer info = hung.advertiseService<ppos::EnvInfo::Request, ppos::EnvInfo::Response>(
      "hung_sim/env_info", never_answer<ppos::EnvInfo::Request, ppos::EnvInfo::Response>);
  ros::ServiceServer reset = hung.advertiseService<ppos::Reset::Request, ppos::Reset::Response>(
      "hung_sim/reset", never_answer<ppos::Reset::Request, ppos::Reset::Response>);
  int updates = 0;
  ros::NodeHandle nh;
  ros::Subscriber sub = nh.subscribe<ppos::UpdateStats>(
      "/ppos_trainer/updates", 10, [&](const ppos::UpdateStats::ConstPtr&) { ++updates; });
  // 1,024-sample rollouts of ppos_sim_0's 4 environments: 256 steps each.
  EXPECT_TRUE(spin_until([&] { return updates >= 2; }, 90.0))
      << updates << " updates: a call to hung_sim stalled the trainer";
  EXPECT_GT(g_hung_calls.load(), 0) << "the trainer never called hung_sim";
  g_release = true;
  spinner.stop();
}

TEST(TwoTrainers, TheOneWhoseActionsTheSimulatorRefusesLearnsNothingAndSaysSo) {
  ros::NodeHandle nh;
  int updates_a = 0, updates_b = 0;
  ros::Subscriber a = nh.subscribe<ppos::UpdateStats>(
      "/ppos_trainer_a/updates", 10, [&](const ppos::UpdateStats::ConstPtr&) { ++updates_a; });
  ros::Subscriber b = nh.subscribe<ppos::UpdateStats>(
      "/ppos_trainer_b/updates", 10, [&](const ppos::UpdateStats::ConstPtr&) { ++updates_b; });
  std::string refusal;  // the losing trainer's status of the simulator
  ros::Subscriber diagnostics = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& s : m->status) {
          if (s.message.find("driven by the actions of") != std::string::npos) {
            refusal = s.name + ": " + s.message;
            EXPECT_EQ(s.level, diagnostic_msgs::DiagnosticStatus::ERROR) << refusal;
          }
        }
      });
  // The winner learns: 1,024-sample rollouts of the 4 environments.
  ASSERT_TRUE(spin_until([&] { return updates_a + updates_b >= 3; }, 90.0))
      << updates_a << " and " << updates_b << " updates";
  ASSERT_TRUE(spin_until([&] { return !refusal.empty(); }, 30.0))
      << "no trainer reports steps driven by another";
  spin_until([] { return false; }, 2.0);
  // One of them learnt and the other learnt nothing from the steps it did not drive.
  EXPECT_TRUE((updates_a == 0) != (updates_b == 0))
      << "updates: ppos_trainer_a " << updates_a << ", ppos_trainer_b " << updates_b;
  const std::string loser = updates_a == 0 ? "ppos_trainer_a" : "ppos_trainer_b";
  const std::string winner = updates_a == 0 ? "/ppos_trainer_b" : "/ppos_trainer_a";
  EXPECT_NE(refusal.find(loser), std::string::npos) << refusal;
  EXPECT_NE(refusal.find(winner), std::string::npos) << refusal;
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_trainer_threads");
  ros::NodeHandle keep_alive;
  return RUN_ALL_TESTS();
}
