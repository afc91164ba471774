// One trainer fed by several simulator nodes (`~sims`), through the real nodes: training
// reaches the usual return, every simulator's episodes arrive and each gives a share of the
// rollouts, and every update holds exactly the configured number of samples. Parameters of the
// test node select the variant (see two_sims.test, two_sims_respawn.test, late_sim.test):
// - `sims`: the simulators' namespaces, as the trainer's `~sims`;
// - `budget`: the trainer's total_steps; `samples`: rollout_steps x num_envs;
// - `late` [""]: a simulator started late: training must have begun before it comes up;
// - `kill` [""]: a simulator node killed with SIGKILL (roslaunch respawns it) once `kill_at`
//   environment steps are collected and it has given an episode: the trainer must warn that it
//   dropped it (or saw it restart), and episodes of its new session must arrive.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "ppos/EnvInfo.h"
#include "ppos/Episode.h"
#include "ppos/GetAction.h"
#include "ppos/UpdateStats.h"
#include "ppos/envs/task_registry.hpp"
#include "ros_test_support.hpp"

using ppos::test::spin_until;

namespace {

long g_steps = 0;  // the trainer's, at its last update
std::vector<ppos::UpdateStats> g_updates;
std::vector<ppos::Episode> g_episodes;
std::map<std::string, double> g_max_share;  // per simulator status: largest last rollout share
// Per simulator status: its long steps run in roscpp's network thread, at the last status.
std::map<std::string, long> g_network_thread_long_steps;
std::vector<std::string> g_trainer_warnings;

void on_update(const ppos::UpdateStats::ConstPtr& msg) {
  g_steps = static_cast<long>(msg->env_steps);
  g_updates.push_back(*msg);
}

void on_episode(const ppos::Episode::ConstPtr& msg) {
  g_episodes.push_back(*msg);
}

void on_diagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
  const std::string prefix = "ppos_trainer: simulator ";
  for (const auto& status : msg->status) {
    if (status.name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string ns = status.name.substr(prefix.size());
    for (const auto& kv : status.values) {
      if (kv.key == "last rollout share %") {
        const double share = std::atof(kv.value.c_str());
        if (share > g_max_share[ns]) g_max_share[ns] = share;
      } else if (kv.key == "long steps in network thread") {
        g_network_thread_long_steps[ns] = std::atol(kv.value.c_str());
      }
    }
  }
}

void on_log(const rosgraph_msgs::Log::ConstPtr& msg) {
  if (msg->name == "/ppos_trainer" && msg->level == rosgraph_msgs::Log::WARN)
    g_trainer_warnings.push_back(msg->msg);
}

bool env_info(const std::string& ns, ppos::EnvInfo::Response& out) {
  ppos::EnvInfo info;
  if (!ros::service::call(ns + "/env_info", info) || !info.response.success) return false;
  out = info.response;
  return true;
}

/// Mean return of 5 deterministic episodes on fresh environments, each action asked of the
/// trainer (as trainer.test does).
double test_return() {
  // Persistent: thousands of calls, each on a connection of its own, fail now and then under
  // load (see test_trainer.cpp).
  ros::ServiceClient client =
      ros::NodeHandle().serviceClient<ppos::GetAction>("/ppos_trainer/get_action", true);
  auto task = ppos::envs::make_task("InvertedPendulum");
  std::vector<double> obs(4);
  double total = 0.0;
  const int episodes = 5;
  for (int e = 0; e < episodes; ++e) {
    task->seed(1000 + e);
    task->reset(obs.data());
    for (bool done = false; !done;) {
      ppos::GetAction srv;
      srv.request.observation = obs;
      if (!client.call(srv) || !srv.response.success) {
        ADD_FAILURE() << "get_action failed: " << srv.response.message;
        return 0.0;
      }
      const ppos::envs::StepOutcome out = task->step(
          srv.response.action.data(), static_cast<int>(srv.response.action.size()), obs.data());
      total += out.reward;
      done = out.terminated || out.truncated;
    }
  }
  return total / episodes;
}

}  // namespace

TEST(MultiSim, TrainsFromEverySimulator) {
  ros::NodeHandle nh, pnh("~");
  ros::Subscriber updates = nh.subscribe("/ppos_trainer/updates", 1000, on_update);
  ros::Subscriber episodes = nh.subscribe("/ppos_trainer/episodes", 100000, on_episode);
  ros::Subscriber diagnostics = nh.subscribe("/diagnostics", 1000, on_diagnostics);
  ros::Subscriber log = nh.subscribe("/rosout", 1000, on_log);
  std::vector<std::string> sims;
  ASSERT_TRUE(pnh.getParam("sims", sims));
  const int budget = pnh.param("budget", 60000);
  const int samples = pnh.param("samples", 2048);
  const std::string kill = pnh.param<std::string>("kill", "");
  const int kill_at = pnh.param("kill_at", 20000);

  const std::string late = pnh.param<std::string>("late", "");
  if (!late.empty()) {
    // Training starts with the simulators that are up; the late one joins when it appears.
    ppos::EnvInfo::Response info;
    ASSERT_TRUE(spin_until([&] { return env_info(late, info); }, 60.0)) << late << " never came up";
    EXPECT_GT(g_steps, 0) << "no update before " << late << " came up";
  }
  long respawned_at = -1;  // the trainer's steps when the killed simulator was back
  if (!kill.empty()) {
    ASSERT_TRUE(spin_until([&] { return g_steps >= kill_at; }, 120.0))
        << "training stopped at " << g_steps;
    // Killed before the trainer answered it once, a simulator that joined late would have
    // nothing to drop: its respawn is then its first session (only the stall is warned of).
    const std::string resolved = ros::names::resolve(kill);
    ASSERT_TRUE(spin_until(
        [&] {
          for (const ppos::Episode& e : g_episodes)
            if (e.sim == resolved) return true;
          return false;
        },
        120.0))
        << "no episode of " << resolved << " to kill it after";
    ppos::EnvInfo::Response before, after;
    ASSERT_TRUE(env_info(kill, before));
    const int pid = ppos::test::node_pid(kill);
    ASSERT_GT(pid, 0) << "no pid for " << kill;
    ASSERT_EQ(::kill(pid, SIGKILL), 0) << "could not kill " << kill << " (pid " << pid << ")";
    ASSERT_TRUE(
        spin_until([&] { return env_info(kill, after) && after.session != before.session; }, 60.0))
        << kill << " did not come back";
    respawned_at = g_steps;
  }

  ASSERT_TRUE(spin_until([&] { return g_steps >= budget; }, 300.0))
      << "training stopped at " << g_steps;
  spin_until([] { return false; }, 2.0);  // the last episodes and statuses

  // Every update learns from exactly the configured rollout, whichever simulators gave it.
  ASSERT_FALSE(g_updates.empty());
  for (const ppos::UpdateStats& u : g_updates) {
    EXPECT_EQ(u.samples, static_cast<std::uint32_t>(samples)) << "update " << u.update;
  }
  // Every simulator's episodes arrive, named after it, and it had a share of a rollout.
  std::map<std::string, int> per_sim;
  for (const ppos::Episode& e : g_episodes) ++per_sim[e.sim];
  for (const std::string& ns : sims) {
    const std::string resolved = ros::names::resolve(ns);
    EXPECT_GT(per_sim[resolved], 0) << "no episode of " << resolved;
    EXPECT_GT(g_max_share[resolved], 0.0) << "no share of a rollout for " << resolved;
    // An update, evaluation or the end in the network thread holds every simulator's messages
    // and every service: each is handed to the spinner, even when another simulator's step
    // made it long after its delivery.
    ASSERT_TRUE(g_network_thread_long_steps.count(resolved)) << "no status of " << resolved;
    EXPECT_EQ(g_network_thread_long_steps[resolved], 0) << resolved;
  }
  for (const auto& [ns, count] : per_sim) {
    bool listed = false;
    for (const std::string& s : sims) listed = listed || ros::names::resolve(s) == ns;
    EXPECT_TRUE(listed) << count << " episodes of an unknown simulator '" << ns << "'";
  }
  if (!kill.empty()) {
    const std::string resolved = ros::names::resolve(kill);
    bool warned = false;
    for (const std::string& w : g_trainer_warnings)
      // Dropped after sim_timeout, or, when its respawn answered before the timeout ran out
      // (a long update under load delays the actions that start it), seen as a new session:
      // either way its episodes in progress are cut and nothing is mixed.
      warned = warned || (w.find(resolved) != std::string::npos &&
                          (w.find("dropped from the rollout") != std::string::npos ||
                           w.find("restarted") != std::string::npos));
    EXPECT_TRUE(warned) << "the trainer did not warn that it dropped (or saw restart) " << resolved;
    int later = 0;
    for (const ppos::Episode& e : g_episodes)
      later += e.sim == resolved && static_cast<long>(e.env_steps) > respawned_at;
    EXPECT_GT(later, 0) << "no episode of " << resolved << " after its respawn (at " << respawned_at
                        << " steps)";
  }
  const double mean = test_return();
  RecordProperty("mean_return", std::to_string(mean));
  EXPECT_GE(mean, 950.0) << "after " << g_steps << " steps";
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_multi_sim");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
