// The nodes' health as diagnostic_msgs/DiagnosticStatus, key by key and level by level,
// without a roscore.

#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <string>

#include "ppos/ros/diagnostic_conversion.hpp"

using namespace ppos;
using diagnostic_msgs::DiagnosticStatus;

namespace {

/// The status's values by key; fails the test on a key given twice.
std::map<std::string, std::string> values(const DiagnosticStatus& status) {
  std::map<std::string, std::string> out;
  for (const auto& kv : status.values) {
    EXPECT_TRUE(out.emplace(kv.key, kv.value).second) << "key given twice: " << kv.key;
  }
  return out;
}

/// A simulator of 8 environments that stepped 500 times and received 510 actions in 2 s.
nodes::SimHealth stepping_sim() {
  nodes::SimHealth h;
  h.task = "InvertedPendulum";
  h.node = "/ppos_sim";
  h.num_envs = 8;
  h.session = 0xabc;
  h.step = 480;
  h.total = {1500, 1530, 2, 1, 3};
  h.period = {500, 510, 0, 0, 0};
  h.period_seconds = 2.0;
  h.seconds_since_action = 0.01;
  h.stall_seconds = 5.0;
  return h;
}

training::SimulatorHealth answered_simulator() {
  training::SimulatorHealth h;
  h.ns = "/ppos_sim";
  h.node = "/ppos_sim";
  h.in_session = true;
  h.session = 0xabc;
  h.answered = 1000;
  h.rollout_samples = h.rollout_total = 800;
  h.last_rollout_samples = h.last_rollout_total = 2048;
  h.wait_seconds = 0.5;
  h.deferred = 3;
  h.long_steps_in_network_thread = 1;
  h.seconds_since_observation = 0.02;
  h.stall_seconds = 5.0;
  return h;
}

training::TrainerHealth training_run() {
  training::TrainerHealth h;
  h.task = "InvertedPendulum";
  h.method = "ppos";
  h.env_steps = 20000;
  h.period_env_steps = 4000;
  h.period_seconds = 2.0;
  h.times.simulator = 3.0;
  h.times.acting = 1.0;
  h.times.updating = 4.0;
  h.times.evaluating = 2.0;
  h.budget_used = 20000;
  h.budget_total = 60000;
  h.budget_unit = "env_steps";
  h.budget_per_second = 1000.0;
  return h;
}

}  // namespace

TEST(DiagnosticConversion, SteppingSimulatorIsOkWithItsRatesSessionAndRefusedCounts) {
  DiagnosticStatus s;
  s.name = "simulation";
  nodes::fill_status(stepping_sim(), s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK) << s.message;
  EXPECT_EQ(s.name, "simulation");  // the updater's, left alone
  EXPECT_EQ(s.hardware_id, "InvertedPendulum in /ppos_sim");
  const auto v = values(s);
  EXPECT_EQ(v.at("environment steps/s"), "2000.0");  // 500 steps x 8 envs / 2 s
  EXPECT_EQ(v.at("action messages/s"), "255.0");
  EXPECT_EQ(v.at("session"), "abc");
  EXPECT_EQ(v.at("step"), "480");
  EXPECT_EQ(v.at("environments"), "8");
  EXPECT_EQ(v.at("mode"), "lockstep");
  EXPECT_EQ(v.at("refused stale"), "0");
  EXPECT_EQ(v.at("refused stale total"), "2");
  EXPECT_EQ(v.at("refused invalid total"), "1");
  EXPECT_EQ(v.at("refused foreign total"), "3");
  EXPECT_EQ(v.at("pool error"), "");
}

TEST(DiagnosticConversion, SimulatorWarnsOnActionsRefusedInThePeriodByReason) {
  nodes::SimHealth h = stepping_sim();
  h.period.refused_stale = 1;
  h.period.refused_foreign = 2;
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::WARN);
  EXPECT_NE(s.message.find("refused 3 actions"), std::string::npos) << s.message;
  const auto v = values(s);
  EXPECT_EQ(v.at("refused stale"), "1");
  EXPECT_EQ(v.at("refused invalid"), "0");
  EXPECT_EQ(v.at("refused foreign"), "2");
}

TEST(DiagnosticConversion, SimulatorWarnsWhenNoActionCameForLongerThanTheStallLimit) {
  nodes::SimHealth h = stepping_sim();
  h.seconds_since_action = 5.0;  // at the limit: still OK
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK) << s.message;
  h.seconds_since_action = 5.5;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::WARN);
  EXPECT_NE(s.message.find("no action for 5.5 s"), std::string::npos) << s.message;
}

TEST(DiagnosticConversion, FailedPoolIsAnErrorAboveEveryWarning) {
  nodes::SimHealth h = stepping_sim();
  h.seconds_since_action = 60.0;
  h.period.refused_invalid = 4;
  h.pool_error = "cannot load model 'x.xml'";
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::ERROR);
  EXPECT_NE(s.message.find("cannot load model 'x.xml'"), std::string::npos) << s.message;
  EXPECT_EQ(values(s).at("pool error"), "cannot load model 'x.xml'");
}

TEST(DiagnosticConversion, RobotModeSaysSo) {
  nodes::SimHealth h = stepping_sim();
  h.lockstep = false;
  h.robot = true;
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  EXPECT_EQ(values(s).at("mode"), "robot");
  h.robot = false;
  nodes::fill_status(h, s);
  EXPECT_EQ(values(s).at("mode"), "realtime");
}

/// A controller driving a cart-pole at 25 Hz.
nodes::ControllerHealth running_controller() {
  nodes::ControllerHealth h;
  h.task = "CartPoleSwingUp";
  h.node = "/ppos_policy";
  h.joint_states = "/joint_states";
  h.command = "/command";
  h.state = nodes::WatchdogState::kRunning;
  h.enabled = true;
  h.state_age = 0.012;
  h.state_timeout = 0.12;
  h.rate = 25.0;
  h.policy_commands = 750;
  h.safe_commands = 3;
  h.holds = 1;
  return h;
}

TEST(DiagnosticConversion, ControllerIsOkWhileThePolicyDrivesOrItIsDisabled) {
  DiagnosticStatus s;
  nodes::fill_status(running_controller(), s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK) << s.message;
  EXPECT_EQ(s.message, "commanding at 25.0 Hz");
  EXPECT_EQ(s.hardware_id, "CartPoleSwingUp in /ppos_policy");
  auto v = values(s);
  EXPECT_EQ(v.at("state"), "running");
  EXPECT_EQ(v.at("enabled"), "true");
  EXPECT_EQ(v.at("seconds since state"), "0.012");
  EXPECT_EQ(v.at("state timeout s"), "0.120");
  EXPECT_EQ(v.at("safe command"), "zero");
  EXPECT_EQ(v.at("policy commands"), "750");
  EXPECT_EQ(v.at("safe commands"), "3");
  EXPECT_EQ(v.at("holds"), "1");
  EXPECT_EQ(v.at("joint states topic"), "/joint_states");
  EXPECT_EQ(v.at("odometry topic"), "none");
  EXPECT_EQ(v.at("command topic"), "/command");
  nodes::ControllerHealth h = running_controller();
  h.state = nodes::WatchdogState::kDisabled;
  h.enabled = false;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK);
  EXPECT_EQ(s.message, "disabled: no command sent");
}

TEST(DiagnosticConversion, ControllerWarnsWhileItHoldsTheSafeCommandOrWaits) {
  nodes::ControllerHealth h = running_controller();
  h.state = nodes::WatchdogState::kStale;
  h.state_age = 0.5;
  h.safe = nodes::SafeCommand::kLast;
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::WARN);
  EXPECT_EQ(s.message, "holding the last command: state 0.500 s old (state_timeout 0.120 s)");
  h.state = nodes::WatchdogState::kNotFinite;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::WARN);
  EXPECT_EQ(s.message, "holding the last command: the state is not finite");
  h.state = nodes::WatchdogState::kWaiting;
  h.state_age = std::numeric_limits<double>::infinity();
  h.odometry = "/odom";
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::WARN);
  EXPECT_EQ(s.message, "enabled, waiting for a first state on /joint_states and /odom");
  EXPECT_EQ(values(s).at("seconds since state"), "none");
}

TEST(DiagnosticConversion, ControllerWithAMissingJointIsAnError) {
  nodes::ControllerHealth h = running_controller();
  h.state = nodes::WatchdogState::kWaiting;
  h.error = "joint 'hinge' is missing in /joint_states";
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::ERROR);
  EXPECT_EQ(s.message, "joint 'hinge' is missing in /joint_states; no command from it");
  EXPECT_EQ(values(s).at("error"), "joint 'hinge' is missing in /joint_states");
  h.state = nodes::WatchdogState::kStale;  // a complete state came before: held
  h.state_age = 0.25;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::ERROR);
  EXPECT_EQ(s.message,
            "joint 'hinge' is missing in /joint_states; holding the zero command: state 0.250 s "
            "old");
}

TEST(DiagnosticConversion, CountsSinceAnEarlierReportAreTheDifferences) {
  const nodes::SimCounts now{100, 110, 5, 6, 7}, before{40, 45, 5, 2, 1};
  const nodes::SimCounts d = now.since(before);
  EXPECT_EQ(d.steps, 60u);
  EXPECT_EQ(d.action_messages, 65u);
  EXPECT_EQ(d.refused_stale, 0u);
  EXPECT_EQ(d.refused_invalid, 4u);
  EXPECT_EQ(d.refused_foreign, 6u);
  EXPECT_EQ(d.refused(), 10u);
}

TEST(DiagnosticConversion, OneSimulatorHasTheWholeRolloutAndItsWaitingTime) {
  DiagnosticStatus s;
  nodes::fill_status(answered_simulator(), s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK) << s.message;
  EXPECT_EQ(s.hardware_id, "/ppos_sim");
  const auto v = values(s);
  EXPECT_EQ(v.at("rollout samples"), "800");
  EXPECT_EQ(v.at("rollout share %"), "100.0");
  EXPECT_EQ(v.at("last rollout samples"), "2048");
  EXPECT_EQ(v.at("last rollout share %"), "100.0");
  EXPECT_EQ(v.at("session"), "abc");
  EXPECT_EQ(v.at("steps answered"), "1000");
  EXPECT_EQ(v.at("waiting s"), "0.50");
  EXPECT_EQ(v.at("waiting per step ms"), "0.500");
  EXPECT_EQ(v.at("long steps deferred"), "3");
  EXPECT_EQ(v.at("long steps in network thread"), "1");
}

TEST(DiagnosticConversion, SimulatorShareIsItsPartOfTheRollout) {
  training::SimulatorHealth h = answered_simulator();
  h.rollout_samples = 300;
  h.rollout_total = 1200;
  h.last_rollout_samples = 0;
  h.last_rollout_total = 0;  // before the first update
  h.in_session = false;
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  const auto v = values(s);
  EXPECT_EQ(v.at("rollout share %"), "25.0");
  EXPECT_EQ(v.at("last rollout share %"), "0.0");
  EXPECT_EQ(v.at("session"), "none");
  EXPECT_NE(s.message.find("25.0% of the rollout"), std::string::npos) << s.message;
  h.rollout_samples = h.rollout_total = 0;  // just after an update
  h.last_rollout_samples = 400;
  h.last_rollout_total = 1600;
  nodes::fill_status(h, s);
  EXPECT_NE(s.message.find("25.0% of the last rollout"), std::string::npos) << s.message;
}

TEST(DiagnosticConversion, SilentSimulatorWarnsUnlessTheRunIsFinished) {
  training::SimulatorHealth h = answered_simulator();
  h.seconds_since_observation = 6.0;
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::WARN);
  EXPECT_NE(s.message.find("no observation for 6.0 s"), std::string::npos) << s.message;
  h.finished = true;  // a finished run sends no actions: the simulator is silent on purpose
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK) << s.message;
}

TEST(DiagnosticConversion, RefusedSimulatorIsAnErrorNamingWhyEvenWhenSilentOrFinished) {
  training::SimulatorHealth h = answered_simulator();
  h.error = "simulator /b runs task Hopper";
  h.seconds_since_observation = 60.0;  // never heard from: the refusal says more than a stall
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::ERROR);
  EXPECT_EQ(s.message, "refused: simulator /b runs task Hopper");
  h.finished = true;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::ERROR) << s.message;
}

TEST(DiagnosticConversion, TrainingRunHasItsRateTimeBreakdownAndTimeToBudget) {
  DiagnosticStatus s;
  nodes::fill_status(training_run(), s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK) << s.message;
  EXPECT_EQ(s.hardware_id, "ppos on InvertedPendulum");
  const auto v = values(s);
  EXPECT_EQ(v.at("environment steps/s"), "2000.0");
  EXPECT_EQ(v.at("simulator wait s"), "3.000");
  EXPECT_EQ(v.at("simulator wait %"), "30.0");
  EXPECT_EQ(v.at("acting %"), "10.0");
  EXPECT_EQ(v.at("updates %"), "40.0");
  EXPECT_EQ(v.at("evaluations s"), "2.000");
  EXPECT_EQ(v.at("evaluations %"), "20.0");
  EXPECT_EQ(v.at("budget used"), "20000");
  EXPECT_EQ(v.at("budget"), "60000");
  EXPECT_EQ(v.at("budget used %"), "33.3");
  EXPECT_EQ(v.at("time to budget s"), "40");  // 40,000 steps left at 1,000/s
  EXPECT_EQ(v.at("test return"), "none");
}

TEST(DiagnosticConversion, TimeToBudgetIsUnknownBeforeAnyProgressAndTestReturnIsTheLast) {
  training::TrainerHealth h = training_run();
  h.budget_per_second = 0.0;
  h.has_test_return = true;
  h.test_epoch = 3;
  h.test_return = 987.654;
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  const auto v = values(s);
  EXPECT_EQ(v.at("time to budget s"), "unknown");
  EXPECT_EQ(v.at("test return"), "987.65");
  EXPECT_EQ(v.at("test epoch"), "3");
}

TEST(DiagnosticConversion, TrainingStoppedOnAnErrorIsAnError) {
  training::TrainerHealth h = training_run();
  h.error = "the final checkpoint could not be written";
  DiagnosticStatus s;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::ERROR);
  EXPECT_NE(s.message.find("the final checkpoint could not be written"), std::string::npos);
  h.error.clear();
  h.finished = true;
  h.budget_used = h.budget_total;
  nodes::fill_status(h, s);
  EXPECT_EQ(s.level, DiagnosticStatus::OK) << s.message;
  EXPECT_EQ(values(s).at("time to budget s"), "0");
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
