// ppos_train and the nodes give the same bag numbers for a seed: a short training through
// train.launch (simulator and trainer nodes in lockstep, the trainer's bag; as two processes and
// in one nodelet manager) and the same through ppos_train, read with ppos_analyze's reader; every
// non-timing field of every RunInfo, Episode, UpdateStats and Evaluation message must be equal (==,
// through their serialization). A third run with another seed must differ, so the comparison can
// fail.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <ros/serialization.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "ppos/Evaluation.h"
#include "ppos/analysis/bag_reader.hpp"
#include "ros_test_support.hpp"

namespace fs = std::filesystem;
using ppos::test::prefix;
using ppos::test::read_file;
using ppos::test::serialized;
using ppos::test::spin_until;
using ppos::test::TrainLaunch;

namespace {

// The fields that say when, not what: stamps and wall-clock times.
template <class M>
M without_times(M m) {
  m.header.stamp = ros::Time();
  return m;
}
ppos::UpdateStats without_times(ppos::UpdateStats m) {
  m.header.stamp = ros::Time();
  m.steps_per_second = m.update_seconds = 0.0;
  m.simulator_seconds = m.acting_seconds = m.updating_seconds = m.evaluating_seconds = 0.0;
  return m;
}

/// Index of the first message of `a` and `b` that differs in a non-timing field, or -1 if
/// they are equal in number and content.
template <class M>
long first_difference(const std::vector<M>& a, const std::vector<M>& b) {
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (serialized(without_times(a[i])) != serialized(without_times(b[i]))) {
      std::cerr << "first difference, message " << i << ":\n" << a[i] << "---\n" << b[i] << "\n";
      return static_cast<long>(i);
    }
  }
  return a.size() == b.size() ? -1 : static_cast<long>(std::min(a.size(), b.size()));
}

constexpr const char* kRun = "task:=InvertedPendulum total_steps:=16384 epochs:=4 test_episodes:=3";

/// Runs ppos_train (built next to this test) with `flags`; returns its exit status.
int run_ppos_train(const std::string& flags, const std::string& log) {
  const fs::path train = fs::read_symlink("/proc/self/exe").parent_path() / "ppos_train";
  EXPECT_TRUE(fs::exists(train)) << train;
  const int status = std::system((train.string() + " " + flags + " >" + log + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Trains seed 3 through train.launch with `extra` launch arguments on this master, to its
/// end; returns the trainer's bag.
ppos::analysis::RunRecord train_through_the_nodes(const std::string& name,
                                                  const std::vector<std::string>& extra) {
  ros::NodeHandle nh;
  const std::string bag = prefix() + "_" + name + ".bag";
  int evaluations_seen = 0;
  ros::Subscriber sub = nh.subscribe<ppos::Evaluation>(
      "/ppos_trainer/evaluations", 10,
      [&](const ppos::Evaluation::ConstPtr&) { ++evaluations_seen; });
  {
    std::vector<std::string> args = {"bag:=" + bag, "checkpoint:=" + bag + ".ckpt", "seed:=3",
                                     "shutdown_when_done:=false"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::istringstream words(kRun);
    for (std::string w; words >> w;) args.push_back(w);
    const std::string log = prefix() + "_" + name + ".log";
    TrainLaunch launch(args, log);
    EXPECT_TRUE(launch.wait_for_nodes(60.0)) << read_file(log);
    EXPECT_TRUE(spin_until([&] { return evaluations_seen >= 4; }, 300.0))
        << evaluations_seen << " evaluations\n"
        << read_file(log);
    // The trainer writes the bag itself and completes it at the end of the run.
    EXPECT_TRUE(spin_until([&] { return fs::exists(bag) && !fs::exists(bag + ".active"); }, 30.0));
  }
  return ppos::analysis::read_run_record(bag);
}

}  // namespace

TEST(TrainParity, PposTrainAndTheNodesGiveTheSameBagNumbersForASeed) {
  // Two processes over TCPROS, evaluating beside the training; one nodelet manager (the main
  // job's way), in line; ppos_train in line: the same numbers every way.
  const ppos::analysis::RunRecord nodes =
      train_through_the_nodes("nodes", {"background_evaluation:=true"});
  const ppos::analysis::RunRecord nodelets = train_through_the_nodes("nodelets", {"nodelet:=true"});

  const auto train = [&](const std::string& name, int seed) {
    const std::string bag = prefix() + "_" + name + ".bag";
    const std::string flags =
        "--task InvertedPendulum --total-steps 16384 --epochs 4 "
        "--test-episodes 3 --seed " +
        std::to_string(seed) + " --bag " + bag + " --checkpoint " + bag + ".ckpt";
    EXPECT_EQ(run_ppos_train(flags, prefix() + "_" + name + ".log"), 0)
        << read_file(prefix() + "_" + name + ".log");
    return ppos::analysis::read_run_record(bag);
  };
  const ppos::analysis::RunRecord same = train("train", 3);
  const ppos::analysis::RunRecord other = train("other_seed", 4);

  EXPECT_FALSE(same.recovered);
  ASSERT_EQ(nodes.evaluations.size(), 4u);
  EXPECT_GT(nodes.episodes.size(), 50u);
  EXPECT_GE(nodes.updates.size(), 7u);  // 16,384 steps in rollouts of 8 x 256
  EXPECT_GT(nodes.updates.back().gradient_steps, 0u);

  for (const ppos::analysis::RunRecord* run : {&nodes, &nodelets}) {
    SCOPED_TRACE(run->source);
    EXPECT_FALSE(run->recovered);
    EXPECT_EQ(serialized(without_times(run->identity)), serialized(without_times(same.identity)));
    EXPECT_EQ(first_difference(run->episodes, same.episodes), -1);
    EXPECT_EQ(first_difference(run->updates, same.updates), -1);
    EXPECT_EQ(first_difference(run->evaluations, same.evaluations), -1);
    for (std::size_t i = 0; i < std::min(run->evaluations.size(), same.evaluations.size()); ++i)
      EXPECT_EQ(run->evaluations[i].returns, same.evaluations[i].returns) << "epoch " << i + 1;
  }

  // Another seed: other numbers from the first episode on (so the comparison above can fail).
  EXPECT_EQ(first_difference(nodes.episodes, other.episodes), 0);
  EXPECT_EQ(first_difference(nodes.evaluations, other.evaluations), 0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_train_parity");
  ros::NodeHandle keep_alive;
  const int status = RUN_ALL_TESTS();
  // The bags, logs and checkpoints of the runs.
  ppos::test::remove_files_with_prefix(prefix());
  return status;
}
