// The trainer's `~sims` parameter errors (TrainerNode constructed in this process): `sim` and
// `sims` both set, an empty `sims` and a namespace listed twice fail at start with a message
// naming the parameters; a listed simulator that runs another task never joins: the trainer
// logs an error naming it and its task, reports it on /diagnostics, and trains on with the
// first simulator only, every update of exactly the configured rollout.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "ppos/EnvInfo.h"
#include "ppos/Episode.h"
#include "ppos/UpdateStats.h"
#include "ppos/ros/trainer_node.hpp"
#include "ros_test_support.hpp"

using ppos::test::spin_until;

namespace {

/// Parameters of a small InvertedPendulum run under `ns` (2 x 4 environments: 2048 samples a
/// rollout), with no evaluations.
void set_trainer_params(const std::string& ns, int total_steps) {
  ros::NodeHandle p(ns);
  std::string checkpoint;
  ros::NodeHandle("~").getParam("checkpoint", checkpoint);
  p.setParam("method", std::string("ppos"));
  p.setParam("seed", 3);
  p.setParam("total_steps", total_steps);
  p.setParam("rollout_steps", 256);
  p.setParam("repeat", 5);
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
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST(SimsParams, SimAndSimsBothSetFailAtStartNamingBoth) {
  set_trainer_params("/both", 2048);
  ros::NodeHandle p("/both");
  p.setParam("sim", std::string("ppos_sim_0"));
  p.setParam("sims", std::vector<std::string>{"ppos_sim_0"});
  const std::string error = start_error("/both");
  EXPECT_TRUE(contains(error, "'/both/sim'")) << error;
  EXPECT_TRUE(contains(error, "'/both/sims'")) << error;
  EXPECT_TRUE(contains(error, "both set")) << error;
}

TEST(SimsParams, EmptySimsFailsAtStartNamingIt) {
  set_trainer_params("/empty", 2048);
  ros::NodeHandle("/empty").setParam("sims", std::vector<std::string>{});
  const std::string error = start_error("/empty");
  EXPECT_TRUE(contains(error, "'/empty/sims'")) << error;
  EXPECT_TRUE(contains(error, "non-empty list")) << error;
}

TEST(SimsParams, NamespaceListedTwiceFailsAtStartNamingIt) {
  set_trainer_params("/twice", 2048);
  ros::NodeHandle p("/twice");
  p.setParam("sims", std::vector<std::string>{"ppos_sim_0", "ppos_sim_hopper", "ppos_sim_0"});
  std::string error = start_error("/twice");
  EXPECT_TRUE(contains(error, "'/twice/sims' lists /ppos_sim_0 twice")) << error;
  // The same namespace, once relative and once absolute, is the same simulator.
  p.setParam("sims", std::vector<std::string>{"ppos_sim_0", "/ppos_sim_0"});
  error = start_error("/twice");
  EXPECT_TRUE(contains(error, "'/twice/sims' lists /ppos_sim_0 twice")) << error;
}

TEST(SimsParams, SimulatorOfAnotherTaskNeverJoinsAndIsReportedAsAnError) {
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ros::NodeHandle nh;
  std::vector<ppos::UpdateStats> updates;
  std::vector<ppos::Episode> episodes;
  // The trainer's ERROR lines: its node is this process, whose /rosout publisher delivers
  // to this subscriber in-process.
  std::vector<std::string> errors;
  std::string hopper_level, hopper_message, hopper_joined;  // its last /diagnostics status
  std::mutex mutex;
  ros::Subscriber update_sub = nh.subscribe<ppos::UpdateStats>(
      "/mismatch/updates", 1000, [&](const ppos::UpdateStats::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        updates.push_back(*m);
      });
  ros::Subscriber episode_sub = nh.subscribe<ppos::Episode>(
      "/mismatch/episodes", 10000, [&](const ppos::Episode::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        episodes.push_back(*m);
      });
  ros::Subscriber log_sub =
      nh.subscribe<rosgraph_msgs::Log>("/rosout", 1000, [&](const rosgraph_msgs::Log::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        if (m->level == rosgraph_msgs::Log::ERROR) errors.push_back(m->msg);
      });
  ros::Subscriber diagnostics_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 1000, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& status : m->status) {
          if (!contains(status.name, "simulator /ppos_sim_hopper")) continue;
          hopper_level = std::to_string(static_cast<int>(status.level));
          hopper_message = status.message;
          for (const auto& kv : status.values) {
            if (kv.key == "joined") hopper_joined = kv.value;
          }
        }
      });
  // Both simulators up first, so that the trainer starts with the InvertedPendulum one.
  for (const char* ns : {"/ppos_sim_0", "/ppos_sim_hopper"}) {
    ASSERT_TRUE(ros::service::waitForService(std::string(ns) + "/env_info", ros::Duration(60.0)))
        << ns;
  }
  constexpr long kSamples = 2 * 4 * 256;  // num_envs: K x the first simulator's
  constexpr long kUpdates = 4;
  set_trainer_params("/mismatch", kUpdates * kSamples);
  ros::NodeHandle("/mismatch")
      .setParam("sims", std::vector<std::string>{"ppos_sim_0", "ppos_sim_hopper"});
  const auto logged_refusal = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    for (const std::string& e : errors) {
      if (contains(e, "simulator /ppos_sim_hopper runs task Hopper") &&
          contains(e, "the trainer learns InvertedPendulum"))
        return true;
    }
    return false;
  };
  {
    ppos::nodes::TrainerNode trainer(ros::NodeHandle(), ros::NodeHandle("/mismatch"));
    // The join timer asks every second: the refusal comes at once, well before the end.
    ASSERT_TRUE(spin_until(logged_refusal, 30.0)) << "no error naming /ppos_sim_hopper and Hopper";
    ASSERT_TRUE(spin_until([&] { return trainer.finished(); }, 100.0))
        << "stopped at " << updates.size() << " updates";
    spin_until([] { return false; }, 2.0);  // the last messages and a status of the finished run
  }
  // No callback runs from here on: one waiting for `mutex` while this thread held it and
  // joined the spinner's threads was a deadlock (the simulators' /rosout and /diagnostics
  // messages go on coming).
  spinner.stop();
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(updates.size(), static_cast<std::size_t>(kUpdates));
  for (const ppos::UpdateStats& u : updates) {
    EXPECT_EQ(u.samples, static_cast<std::uint32_t>(kSamples)) << "update " << u.update;
  }
  EXPECT_EQ(static_cast<long>(updates.back().env_steps), kUpdates * kSamples);
  ASSERT_FALSE(episodes.empty());
  for (const ppos::Episode& e : episodes) {
    EXPECT_EQ(e.sim, "/ppos_sim_0") << "an episode of " << e.sim;
  }
  EXPECT_EQ(hopper_joined, "false") << "no status of /ppos_sim_hopper with `joined`";
  EXPECT_EQ(hopper_level,
            std::to_string(static_cast<int>(diagnostic_msgs::DiagnosticStatus::ERROR)))
      << hopper_message;
  EXPECT_TRUE(contains(hopper_message, "runs task Hopper")) << hopper_message;
  std::string checkpoint;
  ros::NodeHandle("~").getParam("checkpoint", checkpoint);
  std::remove(checkpoint.c_str());
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sims_params");
  ros::NodeHandle keep_alive;
  return RUN_ALL_TESTS();
}
