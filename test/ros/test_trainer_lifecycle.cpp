// The trainer's ends and its checkpoint: SIGTERM to the trainer process goes through its
// shutdown path (roscpp traps SIGINT only), so the checkpoint is written and a new trainer
// resumes from it; a new run (resume false) does not overwrite that checkpoint unless told to;
// the save_checkpoint service refuses paths outside the checkpoint's directory.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "ppos/Reset.h"
#include "ppos/SaveCheckpoint.h"
#include "ppos/UpdateStats.h"
#include "ppos/core/checkpoint.hpp"
#include "ppos/ros/trainer_node.hpp"
#include "ros_test_support.hpp"

using ppos::test::spin_until;
namespace fs = std::filesystem;

namespace {

std::string dir_param() {
  std::string dir;
  ros::NodeHandle("~").getParam("dir", dir);
  return dir;
}

void set_trainer_params(const std::string& ns, const std::string& checkpoint) {
  ros::NodeHandle p(ns);
  p.setParam("method", std::string("ppos"));
  p.setParam("seed", 3);
  p.setParam("total_steps", 400000);
  p.setParam("rollout_steps", 256);
  p.setParam("actor_hidden", std::vector<int>{32});
  p.setParam("critic_hidden", std::vector<int>{32});
  p.setParam("epochs", 0);
  p.setParam("checkpoint", checkpoint);
  p.setParam("checkpoint_every", 0);
  p.setParam("shutdown_when_done", false);
}

/// The message of the exception the trainer's constructor throws ("" when it does not).
std::string start_error(const std::string& ns) {
  try {
    ppos::nodes::TrainerNode trainer{ros::NodeHandle(), ros::NodeHandle(ns)};
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

bool process_gone(int pid, double timeout) {
  return spin_until([&] { return ::kill(pid, 0) != 0; }, timeout);
}

}  // namespace

TEST(TrainerLifecycle, SigtermWritesTheCheckpointAndANewTrainerResumesIt) {
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const std::string checkpoint = dir_param() + "/run.ckpt";
  long steps = 0;
  ros::NodeHandle nh;
  ros::Subscriber sub = nh.subscribe<ppos::UpdateStats>(
      "/ppos_trainer/updates", 100,
      [&](const ppos::UpdateStats::ConstPtr& m) { steps = static_cast<long>(m->env_steps); });
  ASSERT_TRUE(spin_until([&] { return steps >= 3 * 1024; }, 120.0)) << "no updates";
  ASSERT_FALSE(fs::exists(checkpoint)) << "checkpoint_every 0: none before the end";
  const int pid = ppos::test::node_pid("/ppos_trainer");
  ASSERT_GT(pid, 0);
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  ASSERT_TRUE(process_gone(pid, 30.0)) << "the trainer did not end on SIGTERM";
  ASSERT_TRUE(fs::exists(checkpoint)) << "SIGTERM ended the trainer without its checkpoint";
  const ppos::core::LoadedCheckpoint saved = ppos::core::load_checkpoint(checkpoint);
  EXPECT_GE(saved.agent.env_steps(), steps);

  // A new run on the same path is refused, naming the file; resume:=true goes on from it.
  set_trainer_params("/fresh", checkpoint);
  const std::string error = start_error("/fresh");
  EXPECT_NE(error.find(checkpoint), std::string::npos) << error;
  EXPECT_NE(error.find("exists"), std::string::npos) << error;
  EXPECT_EQ(ppos::core::load_checkpoint(checkpoint).agent.env_steps(), saved.agent.env_steps());

  set_trainer_params("/resumed", checkpoint);
  ros::NodeHandle("/resumed").setParam("resume", true);
  long resumed_steps = 0;
  ros::Subscriber resumed_sub = nh.subscribe<ppos::UpdateStats>(
      "/resumed/updates", 100, [&](const ppos::UpdateStats::ConstPtr& m) {
        resumed_steps = static_cast<long>(m->env_steps);
      });
  // The simulator's session belongs to the trainer that answered it: a new session for this one.
  ppos::Reset reset;
  reset.request.seed = -1;
  ASSERT_TRUE(ros::service::call("/ppos_sim/reset", reset));
  ppos::nodes::TrainerNode trainer(ros::NodeHandle(), ros::NodeHandle("/resumed"));
  ASSERT_TRUE(spin_until([&] { return resumed_steps > saved.agent.env_steps(); }, 120.0));
  EXPECT_EQ((resumed_steps - saved.agent.env_steps()) % 1024, 0);  // whole rollouts on from it

  // save_checkpoint: into the checkpoint's directory, yes; anywhere else, no.
  ppos::SaveCheckpoint inside, outside, climbing;
  inside.request.path = dir_param() + "/now.ckpt";
  outside.request.path = "/tmp/ppos_lifecycle_elsewhere.ckpt";
  climbing.request.path = dir_param() + "/../ppos_lifecycle_climbed.ckpt";
  ASSERT_TRUE(ros::service::call("/resumed/save_checkpoint", inside));
  EXPECT_TRUE(inside.response.success) << inside.response.message;
  EXPECT_TRUE(fs::exists(inside.request.path));
  for (ppos::SaveCheckpoint* call : {&outside, &climbing}) {
    ASSERT_TRUE(ros::service::call("/resumed/save_checkpoint", *call));
    EXPECT_FALSE(call->response.success) << call->request.path;
    EXPECT_NE(call->response.message.find("outside the checkpoint directory"), std::string::npos)
        << call->response.message;
    EXPECT_FALSE(fs::exists(call->request.path)) << call->request.path;
  }
  spinner.stop();
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_trainer_lifecycle");
  ros::NodeHandle keep_alive;
  const int status = RUN_ALL_TESTS();
  std::error_code ec;
  fs::remove_all(dir_param(), ec);
  return status;
}
