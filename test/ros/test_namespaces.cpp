// Two trainings on one master, each in its own namespace (issue 23): training a is
// train.launch included in <group ns="a"> by namespaces.test, training b is train.launch
// ns:=b started here. Each writes a complete run bag of its own budget (its run_info, every
// update and evaluation, the episodes of its own simulator), its episode bag in its own
// frames (a/eval/<body>), its messages on its own topics (b runs in a nodelet manager, a over
// TCPROS), and the shared tf tree holds both
// simulators' frames, a/env0/<body> and b/env0/<body>, and no unprefixed env0/<body>.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "ppos/Episode.h"
#include "ppos/Evaluation.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ros_test_support.hpp"

namespace fs = std::filesystem;
using ppos::test::prefix;
using ppos::test::read_file;
using ppos::test::spin_until;
using ppos::test::TrainLaunch;

namespace {

bool starts_with(const std::string& s, const std::string& start) {
  return s.compare(0, start.size(), start) == 0;
}

/// Waits for the run bag at `path` to be complete (renamed from BAG.active when closed).
bool bag_complete(const std::string& path, double timeout) {
  return spin_until([&] { return fs::exists(path) && !fs::exists(path + ".active"); }, timeout);
}

/// Checks the run bag of training `ns` (seed `seed`): 4096 steps in rollouts of 8 x 256, two
/// evaluations of one episode, the episodes of /<ns>/ppos_sim.
void expect_complete_run_bag(const std::string& path, const std::string& ns, unsigned seed) {
  SCOPED_TRACE("training " + ns);
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  std::map<std::string, int> count;
  std::set<std::string> sims;
  ppos::RunInfo info;
  std::vector<ppos::Evaluation> evaluations;
  std::vector<ppos::UpdateStats> updates;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    ++count[m.getTopic()];
    if (auto r = m.instantiate<ppos::RunInfo>()) info = *r;
    if (auto e = m.instantiate<ppos::Evaluation>()) evaluations.push_back(*e);
    if (auto u = m.instantiate<ppos::UpdateStats>()) updates.push_back(*u);
    if (auto e = m.instantiate<ppos::Episode>()) sims.insert(e->sim);
  }
  bag.close();
  // The bag's topics are the trainer's as ppos_analyze reads them, whatever its namespace.
  EXPECT_EQ(count["/ppos_trainer/run_info"], 1);
  EXPECT_EQ(info.task, "InvertedPendulum");
  EXPECT_EQ(info.seed, seed);
  EXPECT_EQ(info.total_steps, 4096u);
  ASSERT_EQ(updates.size(), 2u);  // 4096 steps / (8 envs x 256)
  EXPECT_EQ(updates.back().env_steps, 4096u);
  ASSERT_EQ(evaluations.size(), 2u);
  for (std::size_t k = 0; k < evaluations.size(); ++k) {
    EXPECT_EQ(evaluations[k].epoch, k + 1);
    EXPECT_EQ(evaluations[k].env_steps, 2048u * (k + 1));
  }
  EXPECT_EQ(sims, std::set<std::string>{"/" + ns + "/ppos_sim"}) << "episodes of another simulator";
}

/// Checks that every frame of the episode bag at `path` is under `<ns>/eval/`.
void expect_episode_frames(const std::string& path, const std::string& ns) {
  SCOPED_TRACE("episode bag of training " + ns);
  ASSERT_TRUE(fs::exists(path));
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  std::set<std::string> frames;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    if (auto tf = m.instantiate<tf2_msgs::TFMessage>()) {
      for (const auto& t : tf->transforms) frames.insert(t.child_frame_id);
    }
    if (auto markers = m.instantiate<visualization_msgs::MarkerArray>()) {
      for (const auto& marker : markers->markers) {
        if (marker.header.frame_id != "world") frames.insert(marker.header.frame_id);
      }
    }
  }
  bag.close();
  EXPECT_TRUE(frames.count(ns + "/eval/pole")) << "no frame " << ns << "/eval/pole";
  for (const std::string& frame : frames) {
    EXPECT_TRUE(starts_with(frame, ns + "/eval/")) << frame;
  }
}

TEST(Namespaces, TwoTrainingsInTwoNamespacesWriteTheirOwnBagsAndFrames) {
  ros::NodeHandle nh;
  std::set<std::string> tf_frames, tf_parents;
  ros::Subscriber tf_sub =
      nh.subscribe<tf2_msgs::TFMessage>("/tf", 1000, [&](const tf2_msgs::TFMessage::ConstPtr& m) {
        for (const auto& t : m->transforms) {
          tf_frames.insert(t.child_frame_id);
          tf_parents.insert(t.header.frame_id);
        }
      });
  std::map<std::string, std::set<std::string>> marker_frames;  // per simulator
  std::vector<ros::Subscriber> marker_subs;
  for (const std::string ns : {"a", "b"}) {
    marker_subs.push_back(nh.subscribe<visualization_msgs::MarkerArray>(
        "/" + ns + "/ppos_sim/robot_markers", 1,
        [&marker_frames, ns](const visualization_msgs::MarkerArray::ConstPtr& m) {
          for (const auto& marker : m->markers) marker_frames[ns].insert(marker.header.frame_id);
        }));
  }
  int evaluations_b = 0, evaluations_root = 0;
  ros::Subscriber eval_b =
      nh.subscribe<ppos::Evaluation>("/b/ppos_trainer/evaluations", 10,
                                     [&](const ppos::Evaluation::ConstPtr&) { ++evaluations_b; });
  ros::Subscriber eval_root = nh.subscribe<ppos::Evaluation>(
      "/ppos_trainer/evaluations", 10,
      [&](const ppos::Evaluation::ConstPtr&) { ++evaluations_root; });

  const std::string bag_a = prefix() + "_a.bag", bag_b = prefix() + "_b.bag";
  const std::string log_b = prefix() + "_b.log";
  // b in one nodelet manager (/b/ppos_manager): its simulator takes the actions of the manager
  // of its own namespace.
  TrainLaunch b(
      {"ns:=b", "nodelet:=true", "task:=InvertedPendulum", "seed:=2", "total_steps:=4096",
       "epochs:=2", "test_episodes:=1", "record_episodes:=true", "record_every:=1", "bag:=" + bag_b,
       "checkpoint:=" + prefix() + "_b.ckpt", "shutdown_when_done:=false", "output:=screen"},
      log_b);
  ASSERT_TRUE(b.wait_for_nodes(60.0, {"/b/ppos_sim"}, "/b/ppos_trainer")) << read_file(log_b);

  ASSERT_TRUE(bag_complete(bag_a, 300.0)) << "training a's bag was not completed";
  ASSERT_TRUE(bag_complete(bag_b, 300.0)) << read_file(log_b);
  expect_complete_run_bag(bag_a, "a", 1);
  expect_complete_run_bag(bag_b, "b", 2);
  expect_episode_frames(prefix() + "_a_episodes.bag", "a");
  expect_episode_frames(prefix() + "_b_episodes.bag", "b");

  spin_until([&] { return evaluations_b >= 2 && marker_frames.size() == 2; }, 10.0);
  EXPECT_EQ(evaluations_b, 2) << "on /b/ppos_trainer/evaluations";
  EXPECT_EQ(evaluations_root, 0) << "a namespaced trainer published on /ppos_trainer/evaluations";

  // Both simulators on tf, apart: a/env0/<body> and b/env0/<body>, all from `world`.
  for (const char* frame : {"a/env0/pole", "a/env0/cart", "b/env0/pole", "b/env0/cart"}) {
    EXPECT_TRUE(tf_frames.count(frame)) << "no tf frame " << frame;
  }
  for (const std::string& frame : tf_frames) {
    EXPECT_TRUE(starts_with(frame, "a/env0/") || starts_with(frame, "b/env0/"))
        << "tf frame " << frame << " is not under a training's namespace";
  }
  EXPECT_EQ(tf_parents, std::set<std::string>{"world"});
  // Their markers in the same frames.
  for (const std::string ns : {"a", "b"}) {
    ASSERT_FALSE(marker_frames[ns].empty()) << "no markers on /" << ns << "/ppos_sim/robot_markers";
    EXPECT_TRUE(marker_frames[ns].count(ns + "/env0/pole"));
    for (const std::string& frame : marker_frames[ns]) {
      EXPECT_TRUE(frame == "world" || starts_with(frame, ns + "/env0/")) << frame;
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_namespaces");
  ros::NodeHandle keep_alive;
  const int status = RUN_ALL_TESTS();
  // The bags, logs and checkpoints of both trainings.
  ppos::test::remove_files_with_prefix(prefix());
  return status;
}
