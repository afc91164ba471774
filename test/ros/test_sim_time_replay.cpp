// Episode bags on the simulated timeline (issue 23): `rosbag play --clock` of an episode bag,
// under /use_sim_time, gives /clock at the recorded pace and tf at the recorded stamps (what
// RViz needs to replay a test episode as it ran); a training under use_sim_time:=true records
// its run bag although its trainer starts at ros::Time 0, before any /clock.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "ppos/EnvObservation.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ppos/envs/task_registry.hpp"
#include "ppos/ros/episode_bag.hpp"
#include "ppos/training/episode_recording.hpp"
#include "ros_test_support.hpp"

namespace fs = std::filesystem;
using ppos::test::prefix;
using ppos::test::read_file;
using ppos::test::spin_until;

namespace {

/// One recorded pose: the stamp of a /tf message of the bag and eval/pole's translation in it.
struct RecordedPose {
  ros::Time stamp;
  double x = 0.0, y = 0.0, z = 0.0;
};

/// Writes InvertedPendulum episodes with EpisodeBagWriter, as a trainer records its test
/// episodes, until they hold at least `steps` states: without a policy the pole falls within
/// a second, so it takes several (one simulated second apart).
void write_episode_bag(const std::string& path, int steps) {
  const auto task = ppos::envs::make_task("InvertedPendulum");
  ppos::nodes::EpisodeBagWriter writer(path, task->model());
  std::vector<double> obs(static_cast<std::size_t>(task->obs_dim()));
  const std::vector<double> action(static_cast<std::size_t>(task->act_dim()), 0.0);
  for (int states = 0; states < steps;) {
    ppos::training::EpisodeRecording episode;
    task->reset(obs.data());
    episode.add(0, *task, obs.data(), nullptr, 0.0, false, false);
    for (int t = 1; t <= 1000; ++t) {
      const ppos::envs::StepOutcome o = task->step(action.data(), task->act_dim(), obs.data());
      episode.add(t, *task, obs.data(), action.data(), o.reward, o.terminated, o.truncated);
      if (o.terminated || o.truncated) break;
    }
    for (const auto& s : episode.steps) states += s.has_state ? 1 : 0;
    writer.write(episode);
  }
  writer.close();
}

/// eval/pole's pose at every /tf message of the bag at `path`.
std::vector<RecordedPose> recorded_poses(const std::string& path) {
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  std::vector<RecordedPose> poses;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/tf"))) {
    const auto tf = m.instantiate<tf2_msgs::TFMessage>();
    if (!tf) continue;
    for (const auto& t : tf->transforms) {
      if (t.child_frame_id != "eval/pole") continue;
      EXPECT_EQ(t.header.stamp, m.getTime()) << "a transform bagged at another time than its stamp";
      poses.push_back({t.header.stamp, t.transform.translation.x, t.transform.translation.y,
                       t.transform.translation.z});
    }
  }
  return poses;
}

TEST(SimTimeReplay, RosbagPlayClockDrivesTfAtTheRecordedSimulatedStamps) {
  ASSERT_TRUE(ros::Time::isSimTime()) << "the test runs under /use_sim_time";
  const std::string bag_path = prefix() + "_episodes.bag";
  write_episode_bag(bag_path, 60);  // 60 x 0.04 s, and the pauses: some 5 simulated seconds
  const std::vector<RecordedPose> poses = recorded_poses(bag_path);
  ASSERT_GE(poses.size(), 60u);
  // The simulated timeline starts at 1 s (rosbag cannot hold time 0): the reset state first.
  EXPECT_NEAR(poses.front().stamp.toSec(), 1.0, 1e-9);

  ros::NodeHandle nh;
  // Each /clock with the wall time it came at; each tf message with the clock when it came.
  std::vector<std::pair<double, double>> clocks;  // (wall, clock)
  ros::Subscriber clock_sub = nh.subscribe<rosgraph_msgs::Clock>(
      "/clock", 1000, [&](const rosgraph_msgs::Clock::ConstPtr& m) {
        clocks.emplace_back(ros::WallTime::now().toSec(), m->clock.toSec());
      });
  int pole_messages = 0;
  double worst_lag = 0.0;  // |ros::Time::now() - stamp| of the tf messages, in seconds
  ros::Subscriber tf_sub =
      nh.subscribe<tf2_msgs::TFMessage>("/tf", 1000, [&](const tf2_msgs::TFMessage::ConstPtr& m) {
        for (const auto& t : m->transforms) {
          if (t.child_frame_id != "eval/pole") continue;
          ++pole_messages;
          worst_lag = std::max(worst_lag, std::abs((ros::Time::now() - t.header.stamp).toSec()));
        }
      });
  tf2_ros::Buffer buffer(ros::Duration(30.0));
  tf2_ros::TransformListener listener(buffer);
  spin_until([] { return false; }, 1.0);  // the subscriptions registered

  ASSERT_EQ(std::system(("rosbag play --clock -q -d 1 " + bag_path + " &").c_str()), 0);
  ASSERT_TRUE(spin_until(
      [&] { return pole_messages >= static_cast<int>(poses.size()) || clocks.size() > 2000; },
      30.0))
      << pole_messages << " of " << poses.size() << " eval/pole transforms";
  spin_until([] { return false; }, 1.0);  // the last ones into the listener's buffer

  // tf is played at the simulated time of /clock: a transform arrives when the clock is at its
  // stamp (a frame or two of /clock at 100 Hz, plus scheduling), never seconds apart.
  EXPECT_EQ(pole_messages, static_cast<int>(poses.size()));
  // (0.5 s leaves room for a loaded machine; a replay off the simulated timeline is seconds off.)
  EXPECT_LT(worst_lag, 0.5) << "tf stamps apart from /clock";
  // The listener has every recorded pose at its recorded stamp.
  for (const RecordedPose& p : poses) {
    geometry_msgs::TransformStamped t;
    try {
      t = buffer.lookupTransform("world", "eval/pole", p.stamp);
    } catch (const tf2::TransformException& e) {
      ADD_FAILURE() << "at " << p.stamp << ": " << e.what();
      continue;
    }
    EXPECT_EQ(t.header.stamp, p.stamp);
    EXPECT_NEAR(t.transform.translation.x, p.x, 1e-9) << "at " << p.stamp;
    EXPECT_NEAR(t.transform.translation.y, p.y, 1e-9) << "at " << p.stamp;
    EXPECT_NEAR(t.transform.translation.z, p.z, 1e-9) << "at " << p.stamp;
  }
  // /clock covers the episode, at the recorded pace (rosbag play -r 1: one simulated second
  // per second of wall time).
  ASSERT_GE(clocks.size(), 10u);
  std::size_t first = 0;
  while (first < clocks.size() && clocks[first].second < poses.front().stamp.toSec()) ++first;
  ASSERT_LT(first + 1, clocks.size());
  const double simulated = clocks.back().second - clocks[first].second;
  const double wall = clocks.back().first - clocks[first].first;
  EXPECT_GE(clocks.back().second, poses.back().stamp.toSec() - 0.05);
  EXPECT_GT(simulated, 1.5);
  EXPECT_NEAR(simulated / wall, 1.0, 0.25) << simulated << " s simulated in " << wall << " s";
  for (std::size_t k = 1; k < clocks.size(); ++k) {
    EXPECT_GE(clocks[k].second, clocks[k - 1].second) << "/clock went back";
  }
  fs::remove(bag_path);
}

TEST(SimTimeReplay, ATrainingUnderSimTimeRecordsItsRunFromTimeZeroOn) {
  const std::string bag = prefix() + "_run.bag", log = prefix() + "_run.log";
  ppos::test::TrainLaunch launch(
      {"use_sim_time:=true", "task:=InvertedPendulum", "seed:=3", "total_steps:=2048", "epochs:=1",
       "test_episodes:=1", "record_episodes:=true", "record_every:=1", "bag:=" + bag,
       "checkpoint:=" + prefix() + "_run.ckpt", "output:=screen"},
      log);
  // The end of the budget ends the launch (shutdown_when_done), with both bags complete.
  ASSERT_TRUE(spin_until([&] { return launch.ended(); }, 200.0)) << read_file(log);
  EXPECT_EQ(launch.status(), 0) << read_file(log);
  ASSERT_TRUE(fs::exists(bag)) << read_file(log);
  rosbag::Bag run(bag, rosbag::bagmode::Read);
  std::map<std::string, int> count;
  ros::Time run_info_time;
  for (const rosbag::MessageInstance& m : rosbag::View(run)) {
    ++count[m.getTopic()];
    EXPECT_GE(m.getTime(), ros::TIME_MIN) << m.getTopic();
    if (m.getTopic() == "/ppos_trainer/run_info") run_info_time = m.getTime();
  }
  run.close();
  EXPECT_EQ(count["/ppos_trainer/run_info"], 1);
  // Written before the simulator's clock left 0 (it waits for the trainer's first actions):
  // at ros::TIME_MIN, where rosbag would have refused time 0.
  EXPECT_EQ(run_info_time, ros::TIME_MIN);
  EXPECT_EQ(count["/ppos_trainer/updates"], 1);  // 2048 steps / (8 envs x 256)
  EXPECT_EQ(count["/ppos_trainer/evaluations"], 1);
  // The episode bag on the simulated timeline, from 1 s on.
  const std::string episodes = prefix() + "_run_episodes.bag";
  ASSERT_TRUE(fs::exists(episodes));
  rosbag::Bag episode_bag(episodes, rosbag::bagmode::Read);
  rosbag::View view(episode_bag, rosbag::TopicQuery("/ppos_eval/observations"));
  ASSERT_GT(view.size(), 0u);
  EXPECT_NEAR(view.getBeginTime().toSec(), 1.0, 1e-9);
  episode_bag.close();
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_time_replay");
  ros::NodeHandle keep_alive;
  const int status = RUN_ALL_TESTS();
  ppos::test::remove_files_with_prefix(prefix());
  return status;
}
