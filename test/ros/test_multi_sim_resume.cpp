// Resume with any number of simulators (TrainerNode constructed in this process, against two
// simulator nodes of 4 environments): a run of two simulators stopped mid-run resumes with the
// same two from its checkpoint's counts to the end of its budget, every update of exactly the
// configured rollout and episodes of both after the resume; its checkpoint then resumes with
// one simulator, and the checkpoint of a one-simulator run resumes with two. The rollout's
// width is the checkpoint's throughout.

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "ppos/EnvAction.h"
#include "ppos/Episode.h"
#include "ppos/UpdateStats.h"
#include "ppos/core/checkpoint.hpp"
#include "ppos/ros/trainer_node.hpp"
#include "ros_test_support.hpp"

using ppos::test::spin_until;

namespace {

/// A trainer's ~updates and ~episodes (served by several threads).
struct Recorder {
  std::mutex mutex;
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
  std::size_t num_updates() {
    std::lock_guard<std::mutex> lock(mutex);
    return updates.size();
  }
  /// Episodes per simulator namespace.
  std::map<std::string, int> per_sim() {
    std::lock_guard<std::mutex> lock(mutex);
    std::map<std::string, int> count;
    for (const ppos::Episode& e : episodes) ++count[e.sim];
    return count;
  }
};

std::string checkpoint_path() {
  std::string path;
  ros::NodeHandle("~").getParam("checkpoint", path);
  return path;
}

/// A small InvertedPendulum run under `ns` from `sims` (one entry: given as `sim`), no
/// evaluations; `resume` continues the checkpoint.
void set_trainer_params(const std::string& ns, const std::vector<std::string>& sims,
                        long total_steps, bool resume) {
  ros::NodeHandle p(ns);
  p.setParam("method", std::string("ppos"));
  p.setParam("seed", 3);
  p.setParam("total_steps", static_cast<int>(total_steps));
  p.setParam("rollout_steps", 256);
  p.setParam("repeat", 5);
  p.setParam("actor_hidden", std::vector<int>{32});
  p.setParam("critic_hidden", std::vector<int>{32});
  p.setParam("epochs", 0);
  p.setParam("checkpoint", checkpoint_path());
  p.setParam("checkpoint_every", 0);
  p.setParam("shutdown_when_done", false);
  p.setParam("sim_timeout", 30.0);  // no drop on a loaded machine: not what is tested here
  p.setParam("resume", resume);
  if (sims.size() == 1) {
    p.setParam("sim", sims[0]);
  } else {
    p.setParam("sims", sims);
  }
}

/// The learner's counts in the checkpoint.
struct Counts {
  long env_steps = 0, updates = 0, num_envs = 0, total_steps = 0;
};
Counts checkpoint_counts() {
  const ppos::core::LoadedCheckpoint c = ppos::core::load_checkpoint(checkpoint_path());
  return {c.agent.env_steps(), c.agent.updates(), c.agent.num_envs(), c.agent.config().total_steps};
}

/// Runs a trainer under `ns` to the end of its budget; its messages in `r`.
void run_to_end(const std::string& ns, Recorder& r) {
  ppos::nodes::TrainerNode trainer{ros::NodeHandle(), ros::NodeHandle(ns)};
  ASSERT_TRUE(spin_until([&] { return trainer.finished(); }, 100.0))
      << ns << " stopped at " << r.num_updates() << " updates";
  spin_until([] { return false; }, 1.0);  // the last messages
}

/// A resumed run's updates: numbered on from the checkpoint's, environment steps counted on
/// from the checkpoint's (whose steps include those of the rollout in progress when it was
/// written: collected, never learned from, not collected again), each of exactly `samples`
/// but the last, which learns the rest of the budget (the core's end of an environment-step
/// budget: a checkpoint written mid-rollout leaves one).
void expect_continues(Recorder& r, const Counts& from, long samples, long total_steps) {
  std::lock_guard<std::mutex> lock(r.mutex);
  const long expected = (total_steps - from.env_steps + samples - 1) / samples;
  ASSERT_EQ(static_cast<long>(r.updates.size()), expected);
  for (std::size_t k = 0; k < r.updates.size(); ++k) {
    const ppos::UpdateStats& u = r.updates[k];
    const long n = static_cast<long>(k) + 1;
    const long steps = std::min(from.env_steps + n * samples, total_steps);
    EXPECT_EQ(static_cast<long>(u.update), from.updates + n);
    EXPECT_EQ(static_cast<long>(u.env_steps), steps) << "update " << u.update;
    EXPECT_EQ(static_cast<long>(u.samples), steps - (from.env_steps + (n - 1) * samples))
        << "update " << u.update;
  }
  for (const ppos::Episode& e : r.episodes) {
    EXPECT_GT(static_cast<long>(e.env_steps), from.env_steps) << "an episode before the resume";
  }
}

/// Publishers of the simulators' action topics held by the test process from start to end.
/// The trainers of this process come and go, all under its one caller id: without a
/// publisher that stays, each one's end unadvertised the topic and the next one advertised it
/// again at once, and the simulator, told of both by the master, could be left unconnected
/// to the new publisher: the new trainer's actions were lost, and it waited forever (1 run in
/// 2). A trainer process of its own is a publisher of its own: that race is this test's.
struct KeepActionTopics {
  std::vector<ros::Publisher> pubs;
  KeepActionTopics() {
    ros::NodeHandle nh;
    for (const char* topic : {"/ppos_sim_0/actions", "/ppos_sim_1/actions"})
      pubs.push_back(nh.advertise<ppos::EnvAction>(topic, 4));
  }
};

constexpr long kTwoSimSamples = 2 * 4 * 256;  // rollout_steps x (K x the first's envs)
constexpr long kOneSimSamples = 4 * 256;

}  // namespace

TEST(MultiSimResume, TwoSimulatorsStoppedMidRunResumeWithTwoThenWithOne) {
  ros::AsyncSpinner spinner(2);
  spinner.start();
  std::remove(checkpoint_path().c_str());
  for (const char* ns : {"/ppos_sim_0", "/ppos_sim_1"}) {
    ASSERT_TRUE(ros::service::waitForService(std::string(ns) + "/env_info", ros::Duration(60.0)));
  }
  const std::vector<std::string> both{"ppos_sim_0", "ppos_sim_1"};
  constexpr long kBudget = 10 * kTwoSimSamples;

  // Run A: stopped after its third update, mid-run: its destructor writes the checkpoint.
  Recorder a("/two_a");
  {
    set_trainer_params("/two_a", both, kBudget, false);
    ppos::nodes::TrainerNode trainer(ros::NodeHandle(), ros::NodeHandle("/two_a"));
    ASSERT_TRUE(spin_until([&] { return a.num_updates() >= 3; }, 100.0))
        << "stopped at " << a.num_updates() << " updates";
    ASSERT_FALSE(trainer.finished());
  }
  const Counts stopped = checkpoint_counts();
  ASSERT_GE(stopped.updates, 3);
  ASSERT_LT(stopped.env_steps, kBudget) << "run A was not stopped mid-run";
  EXPECT_EQ(stopped.num_envs, 8);

  // Run B: the same two simulators resume it, with a longer budget (some 39 rollouts): each
  // starts when it republishes the step that run A left unanswered, up to half a second after
  // the trainer subscribed (7 rollouts took 0.5 s here), and then steps every environment past
  // the time limit of 1000 steps unless it has less than a tenth of the samples.
  constexpr long kResumedBudget = kBudget + 32 * kTwoSimSamples;
  Recorder b("/two_b");
  set_trainer_params("/two_b", both, kResumedBudget, true);
  run_to_end("/two_b", b);
  expect_continues(b, stopped, kTwoSimSamples, kResumedBudget);
  EXPECT_GT(b.per_sim()["/ppos_sim_0"], 0) << "no episode of /ppos_sim_0 after the resume";
  EXPECT_GT(b.per_sim()["/ppos_sim_1"], 0) << "no episode of /ppos_sim_1 after the resume";

  // Run C: one simulator of 4 environments resumes the two-simulator checkpoint (8 wide): its
  // rollouts keep the checkpoint's 2048 samples.
  const Counts finished = checkpoint_counts();
  EXPECT_GE(finished.env_steps, kResumedBudget);
  Recorder c("/one_c");
  set_trainer_params("/one_c", {"ppos_sim_0"}, kResumedBudget + 3 * kTwoSimSamples, true);
  run_to_end("/one_c", c);
  expect_continues(c, finished, kTwoSimSamples, kResumedBudget + 3 * kTwoSimSamples);
  const auto c_sims = c.per_sim();
  EXPECT_GT(c_sims.count("/ppos_sim_0"), 0u);
  EXPECT_EQ(c_sims.size(), 1u) << "episodes of another simulator than /ppos_sim_0";
  std::remove(checkpoint_path().c_str());
  spinner.stop();
}

TEST(MultiSimResume, OneSimulatorRunResumesWithTwo) {
  ros::AsyncSpinner spinner(2);
  spinner.start();
  std::remove(checkpoint_path().c_str());
  constexpr long kBudget = 3 * kOneSimSamples;
  Recorder d("/one_d");
  set_trainer_params("/one_d", {"ppos_sim_0"}, kBudget, false);
  run_to_end("/one_d", d);
  const Counts one = checkpoint_counts();
  ASSERT_EQ(one.updates, 3);
  EXPECT_EQ(one.num_envs, 4);

  // Another width asked for explicitly is refused at start, naming the checkpoint and both.
  set_trainer_params("/two_wide", {"ppos_sim_0", "ppos_sim_1"}, kBudget + kOneSimSamples, true);
  ros::NodeHandle("/two_wide").setParam("num_envs", 8);
  try {
    ppos::nodes::TrainerNode trainer(ros::NodeHandle(), ros::NodeHandle("/two_wide"));
    ADD_FAILURE() << "resumed a 4-environment checkpoint with num_envs 8";
  } catch (const std::runtime_error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find(checkpoint_path()), std::string::npos) << what;
    EXPECT_NE(what.find("4 environments; asked: obs 4, act 1, 8 environments"), std::string::npos)
        << what;
  }

  // Two simulators of 4 environments share the checkpoint's rollout of 4 x 256 samples. Each
  // starts when it republishes the step it has waited on since its last run, up to half a
  // second after the trainer subscribed: 16 rollouts (0.5 s here) were sometimes over before
  // the second one had finished an episode. Over 64 each steps its environments past the time
  // limit of 1000 steps (an episode of each, however good the policy), unless one of them has
  // less than a sixteenth of the samples.
  constexpr long kResumedBudget = kBudget + 64 * kOneSimSamples;
  Recorder e("/two_e");
  set_trainer_params("/two_e", {"ppos_sim_0", "ppos_sim_1"}, kResumedBudget, true);
  run_to_end("/two_e", e);
  expect_continues(e, one, kOneSimSamples, kResumedBudget);
  EXPECT_GT(e.per_sim()["/ppos_sim_0"], 0) << "no episode of /ppos_sim_0 after the resume";
  EXPECT_GT(e.per_sim()["/ppos_sim_1"], 0) << "no episode of /ppos_sim_1 after the resume";
  std::remove(checkpoint_path().c_str());
  spinner.stop();
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_multi_sim_resume");
  ros::NodeHandle keep_alive;
  const KeepActionTopics keep;  // for every test: between two of them too
  // The simulators connected to it: no trainer's first actions go out before that.
  for (const ros::Publisher& pub : keep.pubs) ppos::test::wait_for_subscriber(pub, 60.0);
  return RUN_ALL_TESTS();
}
