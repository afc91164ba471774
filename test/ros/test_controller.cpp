// controller.test: ppos_policy in controller mode drives ppos_sim in robot mode over the robot's
// topics only, and the return the simulator measures in real time is within 10% of the same
// checkpoint's lockstep evaluation from the same initial states.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/SetBool.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "ppos/Episode.h"
#include "ppos/Evaluation.h"
#include "ppos/Reset.h"
#include "ppos/core/checkpoint.hpp"
#include "ppos/core/deterministic_policy.hpp"
#include "ppos/envs/measured_observation.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/taskfile/task_file_loader.hpp"
#include "ros_test_support.hpp"

namespace fs = std::filesystem;
using ppos::test::spin_until;

namespace {

std::string param(const std::string& name) {
  std::string value;
  ros::NodeHandle("~").getParam(name, value);
  return value;
}

int int_param(const std::string& name) {
  int value = 0;
  ros::NodeHandle("~").getParam(name, value);
  return value;
}

double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

std::string list(const std::vector<double>& v) {
  std::string out;
  for (double x : v) {
    char text[32];
    std::snprintf(text, sizeof text, "%s%.2f", out.empty() ? "" : ", ", x);
    out += text;
  }
  return out;
}

/// Topics by the nodes that publish them (`published`) or subscribe them, from the master.
std::map<std::string, std::set<std::string>> topics_of(bool published) {
  XmlRpc::XmlRpcValue request, response, payload;
  request[0] = ros::this_node::getName();
  std::map<std::string, std::set<std::string>> out;
  if (!ros::master::execute("getSystemState", request, response, payload, true)) return out;
  XmlRpc::XmlRpcValue& entries = payload[published ? 0 : 1];
  for (int i = 0; i < entries.size(); ++i) {
    const std::string topic = entries[i][0];
    for (int k = 0; k < entries[i][1].size(); ++k) {
      out[static_cast<std::string>(entries[i][1][k])].insert(topic);
    }
  }
  return out;
}

/// A short training of the cart-pole swing-up by ppos_train (built next to this test), whose
/// final checkpoint appears at `checkpoint` only when complete: the policy nodes load it as
/// soon as it exists.
void train(const std::string& checkpoint, int total_steps) {
  const fs::path binary = fs::read_symlink("/proc/self/exe").parent_path() / "ppos_train";
  ASSERT_TRUE(fs::exists(binary)) << binary;
  const std::string written = checkpoint + ".training";
  const std::string command = binary.string() +
                              " --task CartPoleSwingUp --randomise=false --seed 0 --total-steps " +
                              std::to_string(total_steps) +
                              " --epochs 1 --test-episodes 1 --checkpoint-every 0 --checkpoint " +
                              written + " > " + checkpoint + ".log 2>&1";
  const ros::WallTime start = ros::WallTime::now();
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
  std::cout << "trained " << total_steps << " steps in " << (ros::WallTime::now() - start).toSec()
            << " s" << std::endl;
  fs::rename(written, checkpoint);
}

}  // namespace

TEST(Controller, RealTimeReturnIsWithinTenPercentOfTheLockstepEvaluation) {
  ros::NodeHandle nh;
  const std::string checkpoint = param("prefix") + ".ckpt";
  const int episodes = int_param("episodes");
  const int seed = int_param("seed");
  ASSERT_GT(episodes, 0);

  std::vector<double> lockstep;
  double lockstep_length = 0.0;  // the lockstep episodes' mean length
  ros::Subscriber evaluation_sub = nh.subscribe<ppos::Evaluation>(
      "/lockstep/ppos_policy/evaluation", 1, [&](const ppos::Evaluation::ConstPtr& m) {
        lockstep = m->returns;
        lockstep_length = m->mean_length;
      });
  std::vector<ppos::Episode> real_time;
  bool counting = false;
  ros::Subscriber episode_sub =
      nh.subscribe<ppos::Episode>("/ppos_sim/episodes", 16, [&](const ppos::Episode::ConstPtr& m) {
        if (counting) real_time.push_back(*m);
      });
  long commands = 0;
  ros::Subscriber command_sub = nh.subscribe<std_msgs::Float64MultiArray>(
      "/command", 16, [&](const std_msgs::Float64MultiArray::ConstPtr&) { ++commands; });
  // The controller's watchdog, as its /diagnostics status counts it: holds and safe commands
  // (a state that came late) would make the real-time episodes another experiment.
  std::string watchdog = "(no status)";
  ros::Subscriber diagnostics_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 16, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& s : m->status) {
          if (s.name != "ppos_policy: controller") continue;
          watchdog.clear();
          for (const auto& kv : s.values) {
            if (kv.key == "holds" || kv.key == "safe commands") {
              watchdog += (watchdog.empty() ? "" : ", ") + kv.value + " " + kv.key;
            }
          }
        }
      });

  train(checkpoint, int_param("total_steps"));
  if (HasFatalFailure()) return;
  ASSERT_TRUE(ros::service::waitForService("/ppos_policy/enable", ros::Duration(60.0)));
  ASSERT_TRUE(spin_until([&] { return command_sub.getNumPublishers() > 0; }, 30.0));

  // Disabled at the start: no command.
  spin_until([] { return false; }, 0.5);
  EXPECT_EQ(commands, 0);

  // Over the robot's topics only: the controller reads joint_states and writes command, the
  // simulator the other way round; neither uses the lockstep stream.
  const auto published = topics_of(true), subscribed = topics_of(false);
  const std::set<std::string> own = {"/rosout", "/diagnostics"};
  const auto without = [&](std::set<std::string> topics) {
    for (const std::string& t : own) topics.erase(t);
    return topics;
  };
  EXPECT_EQ(without(published.count("/ppos_policy") ? published.at("/ppos_policy")
                                                    : std::set<std::string>{}),
            std::set<std::string>{"/command"});
  EXPECT_EQ(without(subscribed.count("/ppos_policy") ? subscribed.at("/ppos_policy")
                                                     : std::set<std::string>{}),
            std::set<std::string>{"/joint_states"});
  EXPECT_EQ(
      without(published.count("/ppos_sim") ? published.at("/ppos_sim") : std::set<std::string>{}),
      (std::set<std::string>{"/joint_states", "/ppos_sim/episodes", "/ppos_sim/robot_markers"}));
  EXPECT_EQ(
      without(subscribed.count("/ppos_sim") ? subscribed.at("/ppos_sim") : std::set<std::string>{}),
      std::set<std::string>{"/command"});

  // Enabled, then the simulator restarted with the seed of the lockstep one: its episodes
  // start where the lockstep evaluation's did.
  std_srvs::SetBool enable;
  enable.request.data = true;
  ASSERT_TRUE(ros::service::call("/ppos_policy/enable", enable));
  EXPECT_TRUE(enable.response.success) << enable.response.message;
  ppos::Reset reset;
  reset.request.seed = seed;
  ASSERT_TRUE(ros::service::call("/ppos_sim/reset", reset));
  ASSERT_TRUE(reset.response.success) << reset.response.message;
  counting = true;
  const ros::WallTime start = ros::WallTime::now();
  const long commands_before = commands;
  ASSERT_TRUE(spin_until([&] { return static_cast<int>(real_time.size()) >= episodes; },
                         15.0 * episodes + 30.0))
      << real_time.size() << " episodes";
  const double seconds = (ros::WallTime::now() - start).toSec();
  ASSERT_TRUE(spin_until([&] { return static_cast<int>(lockstep.size()) >= episodes; }, 60.0));

  std::vector<double> returns;
  for (int i = 0; i < episodes; ++i) {
    returns.push_back(real_time[static_cast<std::size_t>(i)].episode_return);
    EXPECT_EQ(real_time[static_cast<std::size_t>(i)].length, 250u);  // the time limit
  }
  lockstep.resize(static_cast<std::size_t>(episodes));
  const double ratio = mean(returns) / mean(lockstep);
  std::cout << "lockstep returns: " << list(lockstep) << " (mean " << mean(lockstep) << ")\n"
            << "real-time returns: " << list(returns) << " (mean " << mean(returns) << ", "
            << seconds << " s, " << commands - commands_before << " commands)\n"
            << "ratio: " << ratio << "\nthe watchdog: " << watchdog << std::endl;
  RecordProperty("lockstep_mean_return", std::to_string(mean(lockstep)));
  RecordProperty("real_time_mean_return", std::to_string(mean(returns)));
  RecordProperty("ratio", std::to_string(ratio));
  // What a failure needs to be read (rostest keeps the test's output out of CI's log).
  const std::string seen =
      "lockstep returns " + list(lockstep) + " (mean length " + std::to_string(lockstep_length) +
      "), real-time returns " + list(returns) + " in " + std::to_string(seconds) + " s, " +
      std::to_string(commands - commands_before) + " commands; the watchdog: " + watchdog;
  EXPECT_GT(mean(lockstep), 20.0) << "the policy has not learnt enough to tell; " << seen;
  EXPECT_EQ(lockstep_length, 250.0) << "the lockstep episodes were cut; " << seen;
  EXPECT_NEAR(ratio, 1.0, 0.1) << seen;
  // At the control rate: 25 commands per second of the episodes.
  EXPECT_NEAR(static_cast<double>(commands - commands_before) / seconds, 25.0, 2.5) << seen;

  // Disabled: one safe command (zeros), then none.
  enable.request.data = false;
  ASSERT_TRUE(ros::service::call("/ppos_policy/enable", enable));
  spin_until([] { return false; }, 0.3);
  const long after_disable = commands;
  spin_until([] { return false; }, 0.5);
  EXPECT_EQ(commands, after_disable);
}

namespace {

/// The second controller's /diagnostics status (name "watched/ppos_policy: controller").
struct WatchedStatus {
  int level = -1;
  std::string message;
};

/// Publishes a joint state of the cart-pole's two joints (or only the slider) every 40 ms
/// for `seconds`, the slider at `x`, while callbacks are served.
void publish_states(ros::Publisher& pub, double seconds, bool with_hinge, double x = 0.1) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    sensor_msgs::JointState s;
    s.header.stamp = ros::Time::now();
    s.name = {"gripper", "slider"};
    s.position = {0.0, x};
    s.velocity = {0.0, 0.0};
    if (with_hinge) {
      s.name.push_back("hinge");
      s.position.push_back(3.0);
      s.velocity.push_back(0.5);
    }
    pub.publish(s);
    spin_until([] { return false; }, 0.04);
  }
}

/// The checkpoint's deterministic action for the state publish_states() sends, computed here
/// from the task file's own observation: what the controller must send for it, bit for bit.
std::vector<double> expected_command(const std::string& checkpoint, double x) {
  ppos::core::DeterministicPolicy policy(ppos::core::load_checkpoint(checkpoint).agent);
  ppos::envs::TaskOptions nominal;
  nominal.randomise = false;
  ppos::envs::MeasuredObservation measured(ppos::envs::make_task("CartPoleSwingUp", "", nominal));
  EXPECT_EQ(measured.set_joints({"slider", "hinge"}, {x, 3.0}, {0.0, 0.5}), "");
  std::vector<double> obs(static_cast<std::size_t>(policy.obs_dim()));
  measured.observe(nullptr, obs.data());
  return policy.act(obs);
}

}  // namespace

TEST(Controller, TheWatchdogHoldsTheLastCommandAndAMissingJointSendsNone) {
  ros::NodeHandle nh;
  ASSERT_TRUE(ros::service::waitForService("/watched/ppos_policy/enable", ros::Duration(60.0)));
  std::vector<std::vector<double>> commands;
  ros::Subscriber command_sub = nh.subscribe<std_msgs::Float64MultiArray>(
      "/watched/command", 64,
      [&](const std_msgs::Float64MultiArray::ConstPtr& m) { commands.push_back(m->data); });
  WatchedStatus status;
  ros::Subscriber diagnostics_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 16, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& s : m->status) {
          if (s.name == "watched/ppos_policy: controller") status = {s.level, s.message};
        }
      });
  ros::Publisher states = nh.advertise<sensor_msgs::JointState>("/test_joint_states", 4);
  ASSERT_TRUE(ppos::test::wait_for_subscriber(states, 30.0));
  ASSERT_TRUE(spin_until([&] { return command_sub.getNumPublishers() > 0; }, 30.0));

  // A joint the observation needs is missing: an error naming it, enabling refused, nothing
  // sent.
  status = {};
  publish_states(states, 2.5, false);
  EXPECT_EQ(status.level, diagnostic_msgs::DiagnosticStatus::ERROR) << status.message;
  EXPECT_NE(status.message.find("joint 'hinge' is missing"), std::string::npos) << status.message;
  std_srvs::SetBool enable;
  enable.request.data = true;
  ASSERT_TRUE(ros::service::call("/watched/ppos_policy/enable", enable));
  EXPECT_FALSE(enable.response.success);
  EXPECT_NE(enable.response.message.find("'hinge'"), std::string::npos) << enable.response.message;
  publish_states(states, 0.3, false);
  EXPECT_TRUE(commands.empty());

  // Complete: enabled, the policy's commands, within the bounds.
  publish_states(states, 0.3, true);
  ASSERT_TRUE(ros::service::call("/watched/ppos_policy/enable", enable));
  EXPECT_TRUE(enable.response.success) << enable.response.message;
  status = {};
  publish_states(states, 2.5, true);
  EXPECT_EQ(status.level, diagnostic_msgs::DiagnosticStatus::OK) << status.message;
  ASSERT_GT(commands.size(), 40u);
  for (const auto& c : commands) {
    ASSERT_EQ(c.size(), 1u);
    EXPECT_LE(std::abs(c[0]), 1.0);
  }
  const std::vector<double> last_policy = commands.back();
  const std::string checkpoint = param("prefix") + ".ckpt";
  EXPECT_EQ(last_policy, expected_command(checkpoint, 0.1));

  // No state: after state_timeout (3 control periods) the last command is held, at the rate.
  commands.clear();
  status = {};
  spin_until([] { return false; }, 2.5);
  EXPECT_EQ(status.level, diagnostic_msgs::DiagnosticStatus::WARN) << status.message;
  EXPECT_NE(status.message.find("holding the last command"), std::string::npos) << status.message;
  ASSERT_GT(commands.size(), 50u);
  for (std::size_t i = 4; i < commands.size(); ++i) EXPECT_EQ(commands[i], last_policy) << i;

  // Fresh state again: the policy resumes (another state, another command).
  commands.clear();
  status = {};
  publish_states(states, 2.5, true, -0.5);
  EXPECT_EQ(status.level, diagnostic_msgs::DiagnosticStatus::OK) << status.message;
  ASSERT_GT(commands.size(), 40u);
  EXPECT_EQ(commands.back(), expected_command(checkpoint, -0.5));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_controller");
  ppos::taskfile::install_task_file_loader();  // CartPoleSwingUp is a task file
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
