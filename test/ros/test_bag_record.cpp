// What a training bag holds, read back with the rosbag API after the recorder closed it, and
// rosbag play of the recorded test episodes.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <signal.h>
#include <tf2_msgs/TFMessage.h>

#include <cstdlib>
#include <filesystem>
#include <set>

#include "ppos/EnvObservation.h"
#include "ppos/Episode.h"
#include "ppos/Evaluation.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ros_test_support.hpp"

using ppos::test::spin_until;
namespace fs = std::filesystem;

namespace {
int g_evaluations = 0;
void on_evaluation(const ppos::Evaluation::ConstPtr&) {
  ++g_evaluations;
}
}  // namespace

TEST(BagRecord, TheTrainingBagHoldsTheRunAndItsEpisodesPlayBack) {
  ros::NodeHandle nh, pnh("~");
  std::string bag_path, episode_bag_path;
  ASSERT_TRUE(pnh.getParam("bag", bag_path));
  ASSERT_TRUE(pnh.getParam("episode_bag", episode_bag_path));
  ros::Subscriber sub = nh.subscribe("/ppos_trainer/evaluations", 10, on_evaluation);
  ASSERT_TRUE(spin_until([] { return g_evaluations >= 4; }, 200.0))
      << g_evaluations << " evaluations";
  ros::WallDuration(1.0).sleep();  // the recorder receives the last messages too

  // Stop the recorder as roslaunch would (SIGINT), so that it closes the bag.
  const int pid = ppos::test::node_pid("/ppos_record");
  ASSERT_GT(pid, 0);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  ASSERT_TRUE(
      spin_until([&] { return fs::exists(bag_path) && !fs::exists(bag_path + ".active"); }, 30.0));

  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  std::map<std::string, int> count;
  ppos::RunInfo info;
  std::vector<ppos::Evaluation> evaluations;
  long last_update_steps = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    ++count[m.getTopic()];
    if (auto r = m.instantiate<ppos::RunInfo>()) info = *r;
    if (auto e = m.instantiate<ppos::Evaluation>()) evaluations.push_back(*e);
    if (auto u = m.instantiate<ppos::UpdateStats>())
      last_update_steps = static_cast<long>(u->env_steps);
  }
  EXPECT_EQ(count["/ppos_trainer/run_info"], 1);
  EXPECT_GT(count["/ppos_trainer/episodes"], 20);
  EXPECT_EQ(count["/ppos_trainer/updates"], 4);  // 8192 steps / (8 envs x 256)
  EXPECT_EQ(last_update_steps, 8192);
  EXPECT_EQ(info.task, "InvertedPendulum");
  EXPECT_EQ(info.method, "pporb");
  EXPECT_EQ(info.seed, 2u);
  EXPECT_EQ(info.total_steps, 8192u);
  EXPECT_DOUBLE_EQ(info.alpha, 0.3);
  EXPECT_EQ(info.eps, 0.2);
  EXPECT_FALSE(info.ppos_version.empty());
  EXPECT_NE(info.config.find("method = pporb"), std::string::npos);
  ASSERT_EQ(evaluations.size(), 4u);
  for (std::size_t k = 0; k < evaluations.size(); ++k) {
    EXPECT_EQ(evaluations[k].epoch, k + 1);
    EXPECT_EQ(evaluations[k].episodes, 3u);
    EXPECT_EQ(evaluations[k].returns.size(), 3u);
    EXPECT_EQ(evaluations[k].env_steps, 2048u * (k + 1));
  }
  bag.close();

  // Test episodes of epochs 2 and 4, step by step; rosbag play republishes them.
  ASSERT_TRUE(fs::exists(episode_bag_path));
  int observations = 0, transforms = 0;
  std::set<std::string> frames;
  ros::Subscriber obs_sub = nh.subscribe<ppos::EnvObservation>(
      "/ppos_eval/observations", 1000, [&](const ppos::EnvObservation::ConstPtr& m) {
        EXPECT_EQ(m->task, "InvertedPendulum");
        EXPECT_EQ(m->observations.size(), 4u);
        ++observations;
      });
  ros::Subscriber tf_sub =
      nh.subscribe<tf2_msgs::TFMessage>("/tf", 1000, [&](const tf2_msgs::TFMessage::ConstPtr& m) {
        for (const auto& t : m->transforms) frames.insert(t.child_frame_id);
        ++transforms;
      });
  ASSERT_EQ(std::system(("rosbag play -q -r 20 --delay 1 " + episode_bag_path + " &").c_str()), 0);
  ASSERT_TRUE(spin_until([&] { return observations > 10 && transforms > 10; }, 60.0))
      << observations << " observations, " << transforms << " tf messages";
  EXPECT_TRUE(frames.count("eval/pole")) << "no eval/pole frame";
  EXPECT_TRUE(frames.count("eval/cart")) << "no eval/cart frame";
  spin_until([] { return false; }, 1.0);
  fs::remove(bag_path);
  fs::remove(episode_bag_path);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_bag_record");
  ros::NodeHandle keep_alive;
  return RUN_ALL_TESTS();
}
