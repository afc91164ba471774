// TrainerNode (constructed in this process) survives a simulator killed with SIGKILL and
// respawned, without losing collected data; a second TrainerNode resumes its checkpoint and
// continues its step count, update count and returns.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <numeric>
#include <vector>

#include "ppos/Episode.h"
#include "ppos/UpdateStats.h"
#include "ppos/ros/trainer_node.hpp"
#include "ros_test_support.hpp"

using ppos::test::spin_until;

namespace {

/// The trainer's messages, appended by the spinner's threads (under `mutex`) and read by the
/// test once the counts it waits for have arrived.
struct Recorder {
  mutable std::mutex mutex;
  std::vector<ppos::UpdateStats> updates;
  std::vector<ppos::Episode> episodes;
  ros::Subscriber update_sub, episode_sub;
  explicit Recorder(const std::string& ns) {
    ros::NodeHandle nh;
    update_sub = nh.subscribe<ppos::UpdateStats>(ns + "/updates", 1000,
                                                 [this](const ppos::UpdateStats::ConstPtr& m) {
                                                   std::lock_guard<std::mutex> lock(mutex);
                                                   updates.push_back(*m);
                                                 });
    episode_sub = nh.subscribe<ppos::Episode>(ns + "/episodes", 10000,
                                              [this](const ppos::Episode::ConstPtr& m) {
                                                std::lock_guard<std::mutex> lock(mutex);
                                                episodes.push_back(*m);
                                              });
  }
  long steps() const {
    std::lock_guard<std::mutex> lock(mutex);
    return updates.empty() ? 0 : static_cast<long>(updates.back().env_steps);
  }
  std::size_t num_updates() const {
    std::lock_guard<std::mutex> lock(mutex);
    return updates.size();
  }
  double mean_return(std::size_t begin, std::size_t end) const {
    double sum = 0.0;
    for (std::size_t k = begin; k < end; ++k) sum += episodes.at(k).episode_return;
    return sum / static_cast<double>(end - begin);
  }
};

void set_trainer_params(const std::string& ns, const std::string& checkpoint, int total_steps,
                        bool resume) {
  ros::NodeHandle p(ns);
  p.setParam("method", std::string("ppos"));
  p.setParam("seed", 3);
  p.setParam("total_steps", total_steps);
  p.setParam("rollout_steps", 256);
  p.setParam("repeat", 10);
  p.setParam("learning_rate", 1e-3);
  p.setParam("actor_hidden", std::vector<int>{64});
  p.setParam("critic_hidden", std::vector<int>{64});
  p.setParam("activation", std::string("tanh"));
  p.setParam("checkpoint", checkpoint);
  p.setParam("checkpoint_every", 0);
  p.setParam("shutdown_when_done", false);
  p.setParam("resume", resume);
}

}  // namespace

TEST(ResumeRestart, SurvivesASimulatorKillAndResumesFromTheCheckpoint) {
  ros::AsyncSpinner spinner(2);
  spinner.start();
  std::string checkpoint;
  ASSERT_TRUE(ros::NodeHandle("~").getParam("checkpoint", checkpoint));
  std::remove(checkpoint.c_str());
  constexpr long kPerUpdate = 4 * 256;

  // Run A: 20 updates, with the simulator killed after the fourth.
  Recorder a("/trainer_a");
  long a_updates = 0;
  double a_early = 0.0, a_late = 0.0;
  {
    set_trainer_params("/trainer_a", checkpoint, 20 * kPerUpdate, false);
    ppos::nodes::TrainerNode trainer(ros::NodeHandle(), ros::NodeHandle("/trainer_a"));
    ASSERT_TRUE(spin_until([&] { return a.steps() >= 4 * kPerUpdate; }, 120.0));
    const int pid = ppos::test::node_pid("/ppos_sim");
    ASSERT_GT(pid, 0) << "no pid for /ppos_sim";
    ASSERT_EQ(::kill(pid, SIGKILL), 0) << "could not kill the simulator (pid " << pid << ")";
    ASSERT_TRUE(spin_until([&] { return trainer.finished(); }, 200.0))
        << "stopped at " << a.steps();
    // The last update's message goes out after the step that finished the run: wait for it
    // (a fixed half second was too short on a loaded machine), then for stragglers.
    spin_until([&] { return a.num_updates() >= 20; }, 30.0);
    ros::WallDuration(0.5).sleep();
    ASSERT_EQ(a.num_updates(), 20u);
    for (std::size_t k = 0; k < a.updates.size(); ++k) {
      // Every rollout is whole and the count goes on across the restart: nothing was lost.
      EXPECT_EQ(a.updates[k].update, k + 1);
      EXPECT_EQ(a.updates[k].samples, kPerUpdate);
      EXPECT_EQ(static_cast<long>(a.updates[k].env_steps), static_cast<long>(k + 1) * kPerUpdate);
    }
    for (std::size_t k = 1; k < a.episodes.size(); ++k) {
      EXPECT_GE(a.episodes[k].env_steps, a.episodes[k - 1].env_steps);
    }
    // Some episode was cut by the restart: it is not reported as a terminal one.
    ASSERT_GE(a.episodes.size(), 40u);
    a_updates = static_cast<long>(a.updates.back().update);
    a_early = a.mean_return(0, 20);
    a_late = a.mean_return(a.episodes.size() - 20, a.episodes.size());
  }  // run A writes its checkpoint

  // Run B resumes and goes on to 30 updates.
  Recorder b("/trainer_b");
  {
    set_trainer_params("/trainer_b", checkpoint, 30 * kPerUpdate, true);
    ppos::nodes::TrainerNode trainer(ros::NodeHandle(), ros::NodeHandle("/trainer_b"));
    ASSERT_TRUE(spin_until([&] { return trainer.finished(); }, 200.0))
        << "stopped at " << b.steps();
    spin_until([&] { return b.num_updates() >= 10; }, 30.0);
    ros::WallDuration(0.5).sleep();
  }
  ASSERT_EQ(b.updates.size(), 10u);
  EXPECT_EQ(static_cast<long>(b.updates.front().update), a_updates + 1);
  EXPECT_EQ(static_cast<long>(b.updates.front().env_steps), 21 * kPerUpdate);
  EXPECT_EQ(static_cast<long>(b.updates.back().env_steps), 30 * kPerUpdate);
  // A good policy plays long episodes: a handful finish in these 10 rollouts.
  ASSERT_GE(b.episodes.size(), 5u);
  EXPECT_GT(static_cast<long>(b.episodes.front().env_steps), 20 * kPerUpdate);
  // The resumed policy performs like the end of run A, not like a fresh start.
  const double b_early = b.mean_return(0, 5);
  EXPECT_GT(a_late, 1.5 * a_early) << "run A did not learn: " << a_early << " -> " << a_late;
  EXPECT_GT(b_early, 0.5 * a_late) << "resumed returns " << b_early << ", end of run A " << a_late;
  EXPECT_GT(b_early, 1.5 * a_early);
  std::remove(checkpoint.c_str());
  spinner.stop();
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_resume_restart");
  ros::NodeHandle keep_alive;
  return RUN_ALL_TESTS();
}
