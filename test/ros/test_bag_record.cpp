// train.launch's recording of a run, through real trainings started by this test with
// roslaunch: the complete bag, read with the rosbag API, holds the run and its recorded test
// episodes play back; that bag cut in half, and the bag of a launch killed with SIGKILL in the
// middle of its run (the trainer included), still give ppos_analyze every message they hold on
// disk: all of the first half, every evaluation published until a few seconds before the kill.
// A randomised task file's bag records the parameters every episode ran with.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <signal.h>
#include <sys/wait.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "ppos/EnvObservation.h"
#include "ppos/Episode.h"
#include "ppos/Evaluation.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ros_test_support.hpp"

using ppos::test::prefix;
using ppos::test::read_file;
using ppos::test::spin_until;
namespace fs = std::filesystem;

namespace {

using ppos::test::serialized;
using ppos::test::TrainLaunch;

/// The arguments of the short InvertedPendulum trainings.
std::vector<std::string> training_args(const std::string& bag, const std::string& more) {
  std::vector<std::string> args = {"task:=InvertedPendulum", "bag:=" + bag,
                                   "checkpoint:=" + bag + ".ckpt", "output:=screen"};
  std::istringstream words(more);
  for (std::string word; words >> word;) args.push_back(word);
  return args;
}

/// Runs ppos_analyze (built next to this test) on `bag` into `out`; returns its exit status.
int run_ppos_analyze(const std::string& bag, const std::string& out) {
  const fs::path analyze = fs::read_symlink("/proc/self/exe").parent_path() / "ppos_analyze";
  EXPECT_TRUE(fs::exists(analyze)) << analyze;
  const std::string command =
      analyze.string() + " --no-figures --out " + out + " " + bag + " >" + out + ".log 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// The data rows of a CSV file written by ppos_analyze (first field of each row).
std::vector<std::string> csv_first_fields(const std::string& path) {
  std::vector<std::string> fields;
  std::istringstream text(read_file(path));
  std::string line;
  std::getline(text, line);  // header
  while (std::getline(text, line)) fields.push_back(line.substr(0, line.find(',')));
  return fields;
}

/// The one file below `dir` whose name ends with `suffix`; empty if there is not exactly one.
std::string only_file_ending(const std::string& dir, const std::string& suffix) {
  std::vector<std::string> found;
  if (!fs::is_directory(dir)) return "";
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().string();
    if (name.size() >= suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      found.push_back(name);
    }
  }
  return found.size() == 1 ? found[0] : "";
}

std::string g_complete_bag;  // written by the first test, cut by the second

TEST(BagRecord, TheTrainingBagHoldsTheRunAndItsEpisodesPlayBack) {
  ros::NodeHandle nh;
  const std::string bag_path = prefix() + ".bag", episode_bag_path = prefix() + "_episodes.bag";
  int evaluations_seen = 0;
  ros::Subscriber sub = nh.subscribe<ppos::Evaluation>(
      "/ppos_trainer/evaluations", 10,
      [&](const ppos::Evaluation::ConstPtr&) { ++evaluations_seen; });
  TrainLaunch launch(training_args(bag_path,
                                   "method:=pporb seed:=2 total_steps:=8192 epochs:=4 "
                                   "test_episodes:=3 record_episodes:=true record_every:=2 "
                                   "shutdown_when_done:=false"),
                     prefix() + "_complete.log");
  ASSERT_TRUE(launch.wait_for_nodes(60.0)) << read_file(prefix() + "_complete.log");
  ASSERT_TRUE(spin_until([&] { return evaluations_seen >= 4; }, 200.0))
      << evaluations_seen << " evaluations";
  // The trainer writes the bag itself and completes it at the end of the run, the last
  // evaluation in it.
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
  g_complete_bag = bag_path;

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
  fs::remove(episode_bag_path);
}

// train.launch num_sims:=2: the bag holds the episodes of both simulators, each named after
// its simulator, and every update of the whole rollout.
TEST(BagRecord, TheBagOfTwoSimulatorsHoldsTheEpisodesOfBoth) {
  ros::NodeHandle nh;
  const std::string bag_path = prefix() + "_two_sims.bag";
  int evaluations_seen = 0;
  ros::Subscriber sub = nh.subscribe<ppos::Evaluation>(
      "/ppos_trainer/evaluations", 10,
      [&](const ppos::Evaluation::ConstPtr&) { ++evaluations_seen; });
  // 2 x 4 environments: rollouts of 256 x 8 = 2048 samples, from both. A simulator that was not
  // up at the trainer's first call joins at its next one, a second later: the budget lasts
  // several seconds, so that both are in the run however the two start.
  TrainLaunch launch(training_args(bag_path,
                                   "num_sims:=2 num_envs:=4 seed:=5 total_steps:=131072 epochs:=2 "
                                   "test_episodes:=2 tf_rate:=0 shutdown_when_done:=false"),
                     prefix() + "_two_sims.log");
  ASSERT_TRUE(launch.wait_for_nodes(60.0, {"/ppos_sim_0", "/ppos_sim_1"}))
      << read_file(prefix() + "_two_sims.log");
  ASSERT_TRUE(spin_until([&] { return evaluations_seen >= 2; }, 200.0))
      << evaluations_seen << " evaluations";
  ASSERT_TRUE(
      spin_until([&] { return fs::exists(bag_path) && !fs::exists(bag_path + ".active"); }, 30.0));

  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  std::map<std::string, int> episodes;  // per simulator
  std::vector<ppos::UpdateStats> updates;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    if (auto e = m.instantiate<ppos::Episode>()) ++episodes[e->sim];
    if (auto u = m.instantiate<ppos::UpdateStats>()) updates.push_back(*u);
  }
  bag.close();
  EXPECT_GT(episodes["/ppos_sim_0"], 0);
  EXPECT_GT(episodes["/ppos_sim_1"], 0);
  EXPECT_EQ(episodes.size(), 2u) << "episodes of another simulator than ppos_sim_0 and ppos_sim_1";
  ASSERT_EQ(updates.size(), 64u);  // 131072 steps / 2048
  for (const ppos::UpdateStats& u : updates) EXPECT_EQ(u.samples, 2048u) << "update " << u.update;
  fs::remove(bag_path);
  fs::remove(bag_path + ".ckpt");
}

// The randomised tasks/CartPoleSwingUp.yaml through two simulators: each episode in the bag
// carries the names and the values its environment drew (issue 22 §2), from ppos_sim's
// observations through the trainer.
TEST(BagRecord, ARandomisedTaskFilesEpisodesRecordTheirParameters) {
  const std::string bag_path = prefix() + "_randomised.bag";
  // 2 x 2 environments, 250-step episodes: 2 per environment in 2048 steps.
  TrainLaunch launch(
      {"task:=CartPoleSwingUp", "bag:=" + bag_path, "checkpoint:=" + bag_path + ".ckpt",
       "output:=screen", "num_sims:=2", "num_envs:=2", "seed:=4", "total_steps:=2048", "epochs:=1",
       "test_episodes:=1", "tf_rate:=0", "shutdown_when_done:=false"},
      prefix() + "_randomised.log");
  ASSERT_TRUE(launch.wait_for_nodes(60.0, {"/ppos_sim_0", "/ppos_sim_1"}))
      << read_file(prefix() + "_randomised.log");
  ASSERT_TRUE(
      spin_until([&] { return fs::exists(bag_path) && !fs::exists(bag_path + ".active"); }, 300.0))
      << read_file(prefix() + "_randomised.log");

  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  std::vector<ppos::Episode> episodes;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    if (auto e = m.instantiate<ppos::Episode>()) episodes.push_back(*e);
  }
  bag.close();
  ASSERT_GE(episodes.size(), 4u);
  std::set<double> pole_masses;
  for (const ppos::Episode& e : episodes) {
    ASSERT_FALSE(e.parameter_names.empty()) << e.sim << " env " << e.env;
    EXPECT_EQ(e.parameter_names.front(), "body_mass/pole");
    ASSERT_EQ(e.parameter_values.size(), e.parameter_names.size());
    EXPECT_GE(e.parameter_values.front(), 0.5);  // the file's scale range of the pole's mass
    EXPECT_LE(e.parameter_values.front(), 2.0);
    pole_masses.insert(e.parameter_values.front());
  }
  EXPECT_EQ(pole_masses.size(), episodes.size()) << "drawn anew for every episode";
  fs::remove(bag_path);
  fs::remove(bag_path + ".ckpt");
}

TEST(BagRecord, TheBagCutInHalfKeepsTheMessagesOfItsFirstHalf) {
  // As a full disk leaves it: the first half of the complete bag, without its index.
  ASSERT_FALSE(g_complete_bag.empty()) << "the complete bag was not written";
  const std::string bytes = read_file(g_complete_bag);
  const std::size_t half = bytes.size() / 2;
  const std::string cut = prefix() + "_cut.bag";
  std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(half));

  // The messages whose bytes lie in the first half, found in the file by their serialization.
  std::map<std::string, std::size_t> in_first_half;
  std::vector<ppos::Evaluation> evaluations;
  {
    rosbag::Bag bag(g_complete_bag, rosbag::bagmode::Read);
    for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
      std::string data;
      if (auto e = m.instantiate<ppos::Evaluation>()) {
        data = serialized(*e);
        evaluations.push_back(*e);
      } else if (auto p = m.instantiate<ppos::Episode>()) {
        data = serialized(*p);
      } else if (auto u = m.instantiate<ppos::UpdateStats>()) {
        data = serialized(*u);
      } else {
        continue;
      }
      const std::size_t at = bytes.find(data);
      ASSERT_NE(at, std::string::npos)
          << "a message on " << m.getTopic() << " is not in the file as it was published "
          << "(the bag compressed it?)";
      if (at + data.size() <= half) ++in_first_half[m.getTopic()];
    }
  }
  ASSERT_GT(in_first_half["/ppos_trainer/evaluations"], 0u) << "the first half holds no evaluation";

  const std::string out = prefix() + "_cut_analysis";
  EXPECT_EQ(run_ppos_analyze(cut, out), 0) << read_file(out + ".log");
  EXPECT_NE(read_file(out + ".log").find("recovered by scanning"), std::string::npos)
      << read_file(out + ".log");
  const std::vector<std::string> epochs =
      csv_first_fields(only_file_ending(out + "/runs", "_evaluations.csv"));
  ASSERT_EQ(epochs.size(), in_first_half["/ppos_trainer/evaluations"]) << read_file(out + ".log");
  for (std::size_t k = 0; k < epochs.size(); ++k) EXPECT_EQ(epochs[k], std::to_string(k + 1));
  EXPECT_EQ(csv_first_fields(only_file_ending(out + "/runs", "_episodes.csv")).size(),
            in_first_half["/ppos_trainer/episodes"]);
  EXPECT_EQ(csv_first_fields(only_file_ending(out + "/runs", "_updates.csv")).size(),
            in_first_half["/ppos_trainer/updates"]);
  fs::remove_all(out);
  fs::remove(out + ".log");
  fs::remove(cut);
  fs::remove(g_complete_bag);
}

TEST(BagRecord, ALaunchKilledMidRunKeepsEveryEvaluationUntilSecondsBeforeTheKill) {
  constexpr double kMargin = 3.0;  // seconds before the kill: what a killed run may lose
  constexpr int kEpochs = 100;
  ros::NodeHandle nh;
  const std::string bag_path = prefix() + "_killed.bag";
  std::vector<std::pair<ros::WallTime, ppos::Evaluation>> received;
  ros::Subscriber sub = nh.subscribe<ppos::Evaluation>(
      "/ppos_trainer/evaluations", 100, [&](const ppos::Evaluation::ConstPtr& m) {
        received.emplace_back(ros::WallTime::now(), *m);
      });
  // 2000 steps per epoch: an evaluation every second or two, for far longer than the test.
  TrainLaunch launch(training_args(bag_path,
                                   "method:=ppos seed:=3 total_steps:=200000 "
                                   "epochs:=" +
                                       std::to_string(kEpochs) + " test_episodes:=2"),
                     prefix() + "_killed.log");
  ASSERT_TRUE(launch.wait_for_nodes(60.0)) << read_file(prefix() + "_killed.log");
  ASSERT_TRUE(spin_until([&] { return received.size() >= 5; }, 200.0))
      << received.size() << " evaluations";
  spin_until([] { return false; }, kMargin + 0.5);
  const ros::WallTime kill_time = ros::WallTime::now();
  launch.kill_all();
  ASSERT_LT(received.size(), static_cast<std::size_t>(kEpochs)) << "the run was not killed mid-run";
  ASSERT_TRUE(fs::exists(bag_path + ".active"));
  ASSERT_FALSE(fs::exists(bag_path));

  std::size_t published_before_margin = 0;
  for (const auto& [time, evaluation] : received) {
    if ((kill_time - time).toSec() >= kMargin) ++published_before_margin;
  }
  ASSERT_GE(published_before_margin, 5u);

  // ppos_analyze, asked for the bag, reads the .active file the killed trainer left.
  const std::string out = prefix() + "_killed_analysis";
  EXPECT_EQ(run_ppos_analyze(bag_path, out), 0) << read_file(out + ".log");
  EXPECT_NE(read_file(out + ".log").find("unindexed"), std::string::npos)
      << read_file(out + ".log");
  const std::string csv = only_file_ending(out + "/runs", "_evaluations.csv");
  const std::vector<std::string> epochs = csv_first_fields(csv);
  EXPECT_GE(epochs.size(), published_before_margin)
      << "recovered " << epochs.size() << " of the " << published_before_margin
      << " evaluations published " << kMargin << " s before the kill (" << received.size()
      << " in all)\n"
      << read_file(out + ".log");
  EXPECT_LE(epochs.size(), received.size());
  std::cout << "killed after " << received.size() << " evaluations (" << published_before_margin
            << " of them " << kMargin << " s before the kill): " << epochs.size() << " recovered"
            << std::endl;
  for (std::size_t k = 0; k < epochs.size() && k < received.size(); ++k) {
    EXPECT_EQ(epochs[k], std::to_string(received[k].second.epoch));
  }
  fs::remove_all(out);
  fs::remove(out + ".log");
  fs::remove(bag_path + ".active");
  fs::remove(bag_path + ".ckpt");
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_bag_record");
  ros::NodeHandle keep_alive;
  const int status = RUN_ALL_TESTS();
  // The logs and checkpoints of the launches, and anything a failed test left.
  ppos::test::remove_files_with_prefix(prefix());
  return status;
}
