// ppos_sim through ROS: dimensions, lockstep stepping, refusal of bad and stale actions and of
// actions from another node than the session's trainer, reproducible trajectories, and the
// episode parameters of a randomised task file.

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "ppos/EnvAction.h"
#include "ppos/EnvInfo.h"
#include "ppos/EnvObservation.h"
#include "ppos/Reset.h"
#include "ros_test_support.hpp"

using ppos::test::spin_until;

namespace {

class SimNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(ros::service::waitForService("/ppos_sim/env_info", ros::Duration(30.0)));
    sub_ = nh_.subscribe("observations", 10, &SimNodeTest::on_obs, this);
    pub_ = nh_.advertise<ppos::EnvAction>("actions", 10);
    ASSERT_TRUE(ppos::test::wait_for_subscriber(pub_, 10.0));
    ASSERT_TRUE(spin_until([&] { return sub_.getNumPublishers() > 0; }, 10.0));
  }

  void on_obs(const ppos::EnvObservation::ConstPtr& msg) { received_.push_back(*msg); }

  ppos::EnvInfo::Response info() {
    ppos::EnvInfo srv;
    EXPECT_TRUE(ros::service::call("/ppos_sim/env_info", srv));
    return srv.response;
  }

  /// Resets the simulator (optionally with a seed) and returns its reset observation.
  ppos::EnvObservation reset(long seed) {
    received_.clear();
    ppos::Reset srv;
    srv.request.seed = seed;
    EXPECT_TRUE(ros::service::call("/ppos_sim/reset", srv));
    EXPECT_TRUE(srv.response.success) << srv.response.message;
    EXPECT_TRUE(spin_until([&] { return !received_.empty(); }, 10.0));
    return received_.back();
  }

  ppos::EnvAction action_for(const ppos::EnvObservation& obs, const std::vector<double>& values) {
    ppos::EnvAction a;
    a.session = obs.session;
    a.step = obs.step;
    a.num_envs = obs.num_envs;
    a.act_dim = 6;
    a.actions = values;
    return a;
  }

  /// Sends `action` and waits for the observation it produces.
  ppos::EnvObservation step(const ppos::EnvAction& action) {
    const std::size_t before = received_.size();
    pub_.publish(action);
    EXPECT_TRUE(spin_until([&] { return received_.size() > before; }, 10.0));
    return received_.back();
  }

  ros::NodeHandle nh_;
  ros::Subscriber sub_;
  ros::Publisher pub_;
  std::vector<ppos::EnvObservation> received_;
};

std::vector<double> pattern(int t) {
  std::vector<double> a(12);
  for (int k = 0; k < 12; ++k) a[k] = std::sin(0.3 * t + k);
  return a;
}

}  // namespace

TEST_F(SimNodeTest, ReportsTheTaskDimensions) {
  const ppos::EnvInfo::Response r = info();
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.task, "HalfCheetah");
  EXPECT_EQ(r.obs_dim, 17u);
  EXPECT_EQ(r.act_dim, 6u);
  EXPECT_EQ(r.num_envs, 2u);
  EXPECT_EQ(r.mode, "lockstep");
  EXPECT_NEAR(r.dt, 0.05, 1e-12);
  ASSERT_EQ(r.action_low.size(), 6u);
  EXPECT_EQ(r.action_low[0], -1.0);
  EXPECT_TRUE(r.parameter_names.empty());  // a C++ task randomises nothing
}

TEST_F(SimNodeTest, PublishesObservationsOfTheTaskDimensionStepByStep) {
  const ppos::EnvObservation first = reset(-1);
  EXPECT_TRUE(first.is_reset);
  EXPECT_EQ(first.step, 0u);
  EXPECT_EQ(first.observations.size(), 2u * 17u);
  const ppos::EnvObservation next = step(action_for(first, pattern(0)));
  EXPECT_FALSE(next.is_reset);
  EXPECT_EQ(next.step, 1u);
  EXPECT_EQ(next.session, first.session);
  EXPECT_EQ(next.observations.size(), 34u);
  EXPECT_EQ(next.rewards.size(), 2u);
  EXPECT_EQ(next.reward_term_names, (std::vector<std::string>{"forward", "ctrl_cost"}));
  EXPECT_EQ(next.reward_terms.size(), 4u);
  EXPECT_NEAR(next.rewards[0], next.reward_terms[0] + next.reward_terms[1], 1e-12);
  EXPECT_NE(next.observations, first.observations);
}

TEST_F(SimNodeTest, BadAndStaleActionsAreRefusedAndStepNothing) {
  const ppos::EnvObservation first = reset(-1);
  const ppos::EnvInfo::Response before = info();
  std::vector<ppos::EnvAction> bad;
  bad.push_back(action_for(first, std::vector<double>(11, 0.0)));  // wrong size
  std::vector<double> nan = pattern(1);
  nan[3] = std::nan("");
  bad.push_back(action_for(first, nan));
  std::vector<double> inf = pattern(1);
  inf[7] = INFINITY;
  bad.push_back(action_for(first, inf));
  for (const auto& a : bad) pub_.publish(a);
  ppos::EnvAction stale = action_for(first, pattern(1));
  stale.step = first.step + 5;  // not the step being waited for
  pub_.publish(stale);
  ppos::EnvAction other_session = action_for(first, pattern(1));
  other_session.session ^= 1;
  pub_.publish(other_session);
  ASSERT_TRUE(spin_until(
      [&] {
        return info().refused_invalid >= before.refused_invalid + 3 &&
               info().refused_stale >= before.refused_stale + 2;
      },
      10.0));
  const ppos::EnvInfo::Response after = info();
  EXPECT_EQ(after.step, before.step) << "a refused action stepped the simulation";
  EXPECT_EQ(received_.size(), 1u) << "a refused action produced an observation";
  // The node is still alive and steps with a good action.
  const ppos::EnvObservation next = step(action_for(first, pattern(1)));
  EXPECT_EQ(next.step, first.step + 1);
  // A duplicate of the action just applied is now stale.
  pub_.publish(action_for(first, pattern(1)));
  ASSERT_TRUE(spin_until([&] { return info().refused_stale >= after.refused_stale + 1; }, 10.0));
  EXPECT_EQ(info().step, next.step);
}

TEST_F(SimNodeTest, TheFirstNodeToAnswerASessionOwnsIt) {
  const ppos::EnvObservation first = reset(-1);
  EXPECT_EQ(info().peer, "") << "a new session has no owner yet";
  EXPECT_EQ(info().node, "/ppos_sim");
  const ppos::EnvObservation next = step(action_for(first, pattern(0)));
  const ppos::EnvInfo::Response owned = info();
  EXPECT_EQ(owned.peer, ros::this_node::getName());
  // Another node (a process of its own) sends a valid action for the step the simulator waits
  // for.
  std::ostringstream values;
  for (double v : pattern(1)) values << ' ' << v;
  const std::string rogue = std::string(PPOS_ROGUE_ACTION_PUBLISHER) + " " +
                            std::to_string(next.session) + " " + std::to_string(next.step) +
                            " 2 6" + values.str();
  ASSERT_EQ(std::system(rogue.c_str()), 0) << rogue;
  ASSERT_TRUE(
      spin_until([&] { return info().refused_foreign >= owned.refused_foreign + 1; }, 20.0));
  const ppos::EnvInfo::Response after = info();
  EXPECT_EQ(after.refused_foreign, owned.refused_foreign + 1);
  EXPECT_EQ(after.refused_stale, owned.refused_stale);
  EXPECT_EQ(after.step, next.step) << "the other node's action was applied";
  // The owner's own action for that step is applied.
  EXPECT_EQ(step(action_for(next, pattern(1))).step, next.step + 1);
  // A new session is anyone's again.
  reset(-1);
  EXPECT_EQ(info().peer, "");
}

TEST(OwnedSimNode, TakesActionsFromTheNamedTrainerOnly) {
  ros::NodeHandle nh;
  std::vector<ppos::EnvObservation> got;
  ros::Subscriber sub = nh.subscribe<ppos::EnvObservation>(
      "/owned/observations", 10,
      [&](const ppos::EnvObservation::ConstPtr& m) { got.push_back(*m); });
  ros::Publisher pub = nh.advertise<ppos::EnvAction>("/owned/actions", 10);
  ASSERT_TRUE(ros::service::waitForService("/owned/ppos_sim/env_info", ros::Duration(30.0)));
  ASSERT_TRUE(ppos::test::wait_for_subscriber(pub, 10.0));
  ASSERT_TRUE(spin_until([&] { return !got.empty(); }, 10.0));  // republished every second
  ppos::EnvInfo before;
  ASSERT_TRUE(ros::service::call("/owned/ppos_sim/env_info", before));
  EXPECT_EQ(before.response.peer, "/ppos_trainer");
  ppos::EnvAction a;
  a.session = before.response.session;
  a.step = before.response.step;
  a.num_envs = 2;
  a.act_dim = 6;
  a.actions = pattern(0);
  pub.publish(a);
  ppos::EnvInfo after;
  ASSERT_TRUE(spin_until(
      [&] {
        return ros::service::call("/owned/ppos_sim/env_info", after) &&
               after.response.refused_foreign >= before.response.refused_foreign + 1;
      },
      10.0));
  EXPECT_EQ(after.response.refused_foreign, before.response.refused_foreign + 1);
  EXPECT_EQ(after.response.step, before.response.step) << "an action of the test was applied";
  EXPECT_EQ(after.response.session, before.response.session);
}

TEST(RandomisedSimNode, SendsEachEnvironmentsEpisodeParametersWithEveryStep) {
  ros::NodeHandle nh;
  std::vector<ppos::EnvObservation> got;
  ros::Subscriber sub = nh.subscribe<ppos::EnvObservation>(
      "/cartpole/observations", 10,
      [&](const ppos::EnvObservation::ConstPtr& m) { got.push_back(*m); });
  ros::Publisher pub = nh.advertise<ppos::EnvAction>("/cartpole/actions", 10);
  ASSERT_TRUE(ros::service::waitForService("/cartpole/ppos_sim/env_info", ros::Duration(30.0)));
  ppos::EnvInfo info;
  ASSERT_TRUE(ros::service::call("/cartpole/ppos_sim/env_info", info));
  const std::vector<std::string>& names = info.response.parameter_names;
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "body_mass/pole");
  ASSERT_TRUE(ppos::test::wait_for_subscriber(pub, 10.0));
  ASSERT_TRUE(spin_until([&] { return !got.empty(); }, 10.0));  // republished every second
  const ppos::EnvObservation first = got.back();
  EXPECT_TRUE(first.is_reset);
  EXPECT_EQ(first.parameter_names, names);
  EXPECT_TRUE(first.episode_parameters.empty());  // no episode has run yet
  ppos::EnvAction a;
  a.session = first.session;
  a.step = first.step;
  a.num_envs = 2;
  a.act_dim = 1;
  a.actions = {0.5, -0.5};
  got.clear();
  pub.publish(a);
  ASSERT_TRUE(spin_until([&] { return !got.empty() && got.back().step == first.step + 1; }, 10.0));
  const ppos::EnvObservation& next = got.back();
  EXPECT_EQ(next.parameter_names, names);
  ASSERT_EQ(next.episode_parameters.size(), 2 * names.size());
  for (int i = 0; i < 2; ++i) {
    const double pole = next.episode_parameters[static_cast<std::size_t>(i) * names.size()];
    EXPECT_GE(pole, 0.5) << "env " << i;  // the file's scale range of the pole's mass
    EXPECT_LE(pole, 2.0) << "env " << i;
  }
  // Each environment draws its own.
  EXPECT_NE(next.episode_parameters[0], next.episode_parameters[names.size()]);
}

TEST_F(SimNodeTest, LockstepGivesTheSameTrajectoryForTheSameSeed) {
  std::vector<std::vector<double>> runs[3];
  const long seeds[3] = {11, 11, 12};
  for (int run = 0; run < 3; ++run) {
    ppos::EnvObservation obs = reset(seeds[run]);
    runs[run].push_back(obs.observations);
    for (int t = 0; t < 30; ++t) {
      obs = step(action_for(obs, pattern(t)));
      runs[run].push_back(obs.observations);
      runs[run].push_back(obs.rewards);
    }
  }
  EXPECT_EQ(runs[0], runs[1]);
  EXPECT_NE(runs[0], runs[2]);
}

TEST_F(SimNodeTest, PublishesSimulatedClockAndBodyPoses) {
  // /use_sim_time is set in the launch file: /clock follows the simulation, and every body of
  // env 0 is broadcast on tf (HalfCheetah: 0.05 s per step, tf at 20 Hz = every step).
  std::vector<double> clock;
  std::set<std::string> frames;
  ros::Subscriber clock_sub = nh_.subscribe<rosgraph_msgs::Clock>(
      "/clock", 100,
      [&](const rosgraph_msgs::Clock::ConstPtr& m) { clock.push_back(m->clock.toSec()); });
  ros::Subscriber tf_sub =
      nh_.subscribe<tf2_msgs::TFMessage>("/tf", 100, [&](const tf2_msgs::TFMessage::ConstPtr& m) {
        for (const auto& t : m->transforms) {
          frames.insert(t.child_frame_id);
          EXPECT_EQ(t.header.frame_id, "world");
        }
      });
  ASSERT_TRUE(spin_until(
      [&] { return clock_sub.getNumPublishers() > 0 && tf_sub.getNumPublishers() > 0; }, 10.0));
  ppos::EnvObservation obs = reset(-1);
  for (int t = 0; t < 5; ++t) obs = step(action_for(obs, pattern(t)));
  ASSERT_TRUE(spin_until([&] { return clock.size() >= 5 && frames.size() >= 7; }, 10.0));
  for (std::size_t k = 1; k < clock.size(); ++k) EXPECT_NEAR(clock[k] - clock[k - 1], 0.05, 1e-9);
  for (const char* body : {"torso", "bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"}) {
    EXPECT_TRUE(frames.count(std::string("env0/") + body)) << "no frame env0/" << body;
  }
  EXPECT_EQ(frames.count("env1/torso"), 0u);  // tf_envs defaults to 1
}

// The frames of the robot markers (and of tf) carry the tf prefix: by default the node's
// namespace (/rt/ppos_sim: rt/env0/<body>; the root one's are env0/<body>, above), or ~tf_prefix.
TEST(SimNodeFrames, TheTfPrefixIsTheNamespaceUnlessGiven) {
  ros::NodeHandle nh;
  std::map<std::string, std::set<std::string>> frames;  // per simulator
  std::vector<ros::Subscriber> subs;
  for (const std::string sim : {"/ppos_sim", "/rt/ppos_sim", "/owned/ppos_sim"}) {
    subs.push_back(nh.subscribe<visualization_msgs::MarkerArray>(
        sim + "/robot_markers", 1,
        [&frames, sim](const visualization_msgs::MarkerArray::ConstPtr& m) {
          for (const auto& marker : m->markers) frames[sim].insert(marker.header.frame_id);
        }));
  }
  ASSERT_TRUE(spin_until([&] { return frames.size() == 3; }, 20.0)) << frames.size();
  EXPECT_TRUE(frames["/ppos_sim"].count("env0/torso"));
  EXPECT_TRUE(frames["/rt/ppos_sim"].count("rt/env0/pole"));
  EXPECT_TRUE(frames["/owned/ppos_sim"].count("robot_a/env0/torso"));
  for (const auto& [sim, sim_frames] : frames) {
    const std::string prefix = sim == "/ppos_sim"      ? "env0/"
                               : sim == "/rt/ppos_sim" ? "rt/env0/"
                                                       : "robot_a/env0/";
    for (const std::string& frame : sim_frames) {
      EXPECT_TRUE(frame == "world" || frame.rfind(prefix, 0) == 0) << sim << ": " << frame;
    }
  }
}

TEST(RealtimeSimNode, StepsAtTheModelRateWithoutActions) {
  ros::NodeHandle nh;
  std::vector<ppos::EnvObservation> got;
  ros::Subscriber sub = nh.subscribe<ppos::EnvObservation>(
      "/rt/observations", 100, [&](const ppos::EnvObservation::ConstPtr& m) { got.push_back(*m); });
  ASSERT_TRUE(spin_until([&] { return got.size() >= 2; }, 20.0));
  const std::size_t before = got.size();
  const ros::WallTime start = ros::WallTime::now();
  spin_until([] { return false; }, 1.0);
  const double rate =
      static_cast<double>(got.size() - before) / (ros::WallTime::now() - start).toSec();
  // InvertedPendulum: dt = 0.04 s, so 25 steps per second of wall time.
  // Paced, not free-running (which would be thousands per second) and not stalled; wide
  // bounds because the machine is shared.
  EXPECT_GT(rate, 5.0);
  EXPECT_LT(rate, 40.0);
  EXPECT_GT(got.back().step, got[before - 1].step);
  EXPECT_FALSE(got.back().is_reset);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_node");
  ros::NodeHandle keep_alive;
  return RUN_ALL_TESTS();
}
