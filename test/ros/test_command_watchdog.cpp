// The controller's watchdog without a roscore: nothing before a state or while disabled, the
// policy while the state is fresh and finite, the safe command (zero or last) while it is not,
// resumption with fresh state, one safe command on disabling.

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "ppos/ros/command_watchdog.hpp"

namespace ppos::nodes {
namespace {

using Send = WatchdogDecision::Send;

TEST(CommandWatchdog, StartsDisabledAndSendsNothingBeforeAState) {
  CommandWatchdog w(2, 0.1, SafeCommand::kZero, false);
  w.state_received(0.0);
  WatchdogDecision d = w.decide(0.01, true);
  EXPECT_EQ(d.send, Send::kNothing);
  EXPECT_EQ(d.state, WatchdogState::kDisabled);
  EXPECT_FALSE(d.changed);
  // Disabling what never sent anything sends nothing.
  w.set_enabled(false);
  EXPECT_EQ(w.decide(0.02, true).send, Send::kNothing);

  CommandWatchdog enabled(2, 0.1, SafeCommand::kZero, true);
  d = enabled.decide(5.0, true);
  EXPECT_EQ(d.send, Send::kNothing);  // no state yet: not even the safe command
  EXPECT_EQ(d.state, WatchdogState::kWaiting);
  EXPECT_TRUE(std::isinf(enabled.state_age(5.0)));
}

TEST(CommandWatchdog, HoldsTheSafeCommandWhileTheStateIsStaleOrNotFiniteAndResumes) {
  for (SafeCommand kind : {SafeCommand::kZero, SafeCommand::kLast}) {
    CommandWatchdog w(2, 0.1, kind, true);
    w.state_received(1.0);
    WatchdogDecision d = w.decide(1.05, true);
    EXPECT_EQ(d.send, Send::kPolicy);
    EXPECT_EQ(d.state, WatchdogState::kRunning);
    EXPECT_TRUE(d.changed);
    const std::vector<double> command{0.5, -0.25};
    w.policy_sent(command.data());
    EXPECT_EQ(w.decide(1.0999, true).send, Send::kPolicy);  // not older than the limit
    d = w.decide(1.1001, true);
    EXPECT_EQ(d.send, Send::kSafe);
    EXPECT_EQ(d.state, WatchdogState::kStale);
    EXPECT_TRUE(d.changed);
    const std::vector<double> zeros(2, 0.0);
    EXPECT_EQ(w.safe_command(), kind == SafeCommand::kZero ? zeros : command);
    d = w.decide(2.0, true);  // held at every tick
    EXPECT_EQ(d.send, Send::kSafe);
    EXPECT_FALSE(d.changed);
    w.state_received(2.0);
    d = w.decide(2.01, true);
    EXPECT_EQ(d.send, Send::kPolicy);
    EXPECT_TRUE(d.changed);
    // A fresh state that is not finite holds too, until a finite one comes.
    d = w.decide(2.02, false);
    EXPECT_EQ(d.send, Send::kSafe);
    EXPECT_EQ(d.state, WatchdogState::kNotFinite);
    EXPECT_EQ(w.decide(2.03, true).send, Send::kPolicy);
  }
}

TEST(CommandWatchdog, TheLastCommandBeforeAnyIsZeros) {
  CommandWatchdog w(3, 0.5, SafeCommand::kLast, true);
  w.state_received(0.0);
  EXPECT_EQ(w.decide(1.0, true).send, Send::kSafe);
  EXPECT_EQ(w.safe_command(), (std::vector<double>{0, 0, 0}));
}

TEST(CommandWatchdog, DisablingSendsTheSafeCommandOnceThenNothing) {
  CommandWatchdog w(1, 0.1, SafeCommand::kZero, false);
  w.set_enabled(true);
  w.state_received(0.0);
  EXPECT_EQ(w.decide(0.01, true).send, Send::kPolicy);
  w.set_enabled(false);
  WatchdogDecision d = w.decide(0.02, true);
  EXPECT_EQ(d.send, Send::kSafe);
  EXPECT_EQ(d.state, WatchdogState::kDisabled);
  EXPECT_EQ(w.decide(0.03, true).send, Send::kNothing);
  // Enabled again: the policy at once, the state being fresh.
  w.set_enabled(true);
  w.state_received(0.04);
  EXPECT_EQ(w.decide(0.05, true).send, Send::kPolicy);
  // Disabled and enabled again between two ticks: nothing owed.
  w.set_enabled(false);
  w.set_enabled(true);
  EXPECT_EQ(w.decide(0.06, true).send, Send::kPolicy);
}

TEST(CommandWatchdog, BadSettingsAreNamed) {
  EXPECT_THROW(CommandWatchdog(1, 0.0, SafeCommand::kZero, false), std::invalid_argument);
  EXPECT_THROW(CommandWatchdog(1, -1.0, SafeCommand::kZero, false), std::invalid_argument);
  EXPECT_EQ(parse_safe_command("last"), SafeCommand::kLast);
  try {
    parse_safe_command("hold");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "safe command 'hold': expected zero or last");
  }
}

}  // namespace
}  // namespace ppos::nodes

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
