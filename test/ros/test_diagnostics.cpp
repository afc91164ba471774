// /diagnostics through the real nodes (diagnostics.test): ppos_sim and ppos_trainer publish
// their statuses with the documented keys and sensible values while they train; a paused
// simulator (SIGSTOP) is a warning in the trainer's status of it, a paused trainer one in the
// simulator's own status, and both are OK again once the other resumes.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>

#include <cstdlib>
#include <map>
#include <string>

#include "ros_test_support.hpp"

using diagnostic_msgs::DiagnosticStatus;
using ppos::test::spin_until;

namespace {

const char* const kSimulation = "ppos_sim: simulation";
const char* const kSimulator = "ppos_trainer: simulator /ppos_sim";
const char* const kTraining = "ppos_trainer: training";

/// The latest status of every name seen on /diagnostics.
class Statuses {
 public:
  Statuses() {
    sub_ = ros::NodeHandle().subscribe<diagnostic_msgs::DiagnosticArray>(
        "/diagnostics", 100, [this](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
          for (const DiagnosticStatus& s : m->status) latest_[s.name] = s;
        });
  }
  bool has(const std::string& name) const { return latest_.count(name) > 0; }
  const DiagnosticStatus& at(const std::string& name) const { return latest_.at(name); }
  /// The value of `key` in the latest status `name` ("" if there is none).
  std::string value(const std::string& name, const std::string& key) const {
    const auto it = latest_.find(name);
    if (it == latest_.end()) return "";
    for (const auto& kv : it->second.values) {
      if (kv.key == key) return kv.value;
    }
    return "";
  }
  double number(const std::string& name, const std::string& key) const {
    return std::atof(value(name, key).c_str());
  }
  bool level_is(const std::string& name, std::uint8_t level) const {
    return has(name) && at(name).level == level;
  }
  void forget() { latest_.clear(); }

 private:
  ros::Subscriber sub_;
  std::map<std::string, DiagnosticStatus> latest_;
};

/// "name: level message" of the latest status, for failure messages.
std::string describe(const Statuses& s, const std::string& name) {
  if (!s.has(name)) return name + ": never seen";
  return name + ": level " + std::to_string(s.at(name).level) + " " + s.at(name).message;
}

/// Stops a process with SIGSTOP; resumes it when it goes out of scope.
class Paused {
 public:
  explicit Paused(int pid) : pid_(pid) { ::kill(pid_, SIGSTOP); }
  ~Paused() { ::kill(pid_, SIGCONT); }

 private:
  int pid_;
};

}  // namespace

TEST(Diagnostics, SimulatorAndTrainerReportTheirHealthWhileTraining) {
  Statuses s;
  // Until an update has run (a last rollout to take a share of) and an evaluation (a return).
  ASSERT_TRUE(spin_until(
      [&] {
        return s.level_is(kSimulation, DiagnosticStatus::OK) &&
               s.number(kSimulation, "environment steps/s") > 0.0 &&
               s.level_is(kSimulator, DiagnosticStatus::OK) &&
               s.number(kSimulator, "last rollout samples") > 0.0 &&
               s.level_is(kTraining, DiagnosticStatus::OK) &&
               s.number(kTraining, "environment steps/s") > 0.0 &&
               s.value(kTraining, "test return") != "none" &&
               !s.value(kTraining, "test return").empty() &&
               // The status of the period in which the evaluation ran may predate its time.
               s.number(kTraining, "evaluations s") > 0.0;
      },
      120.0))
      << describe(s, kSimulation) << "\n"
      << describe(s, kSimulator) << "\n"
      << describe(s, kTraining);

  // The simulator's own status.
  EXPECT_EQ(s.at(kSimulation).hardware_id, "InvertedPendulum in /ppos_sim");
  EXPECT_EQ(s.value(kSimulation, "task"), "InvertedPendulum");
  EXPECT_EQ(s.value(kSimulation, "environments"), "8");
  EXPECT_EQ(s.value(kSimulation, "mode"), "lockstep");
  EXPECT_GT(s.number(kSimulation, "action messages/s"), 0.0);
  EXPECT_GT(s.number(kSimulation, "step"), 0.0);
  EXPECT_FALSE(s.value(kSimulation, "session").empty());
  for (const char* key : {"refused stale", "refused invalid", "refused foreign"}) {
    EXPECT_EQ(s.value(kSimulation, key), "0") << key;  // only the trainer answers
  }
  // Lockstep: one action message per pool step, each stepping all 8 environments.
  EXPECT_NEAR(s.number(kSimulation, "environment steps/s"),
              8.0 * s.number(kSimulation, "action messages/s"),
              0.05 * s.number(kSimulation, "environment steps/s"));

  // The trainer's status of its one simulator: all of every rollout, the same session.
  EXPECT_EQ(s.value(kSimulator, "node"), "/ppos_sim");
  EXPECT_EQ(s.value(kSimulator, "last rollout share %"), "100.0");
  EXPECT_EQ(s.value(kSimulator, "session"), s.value(kSimulation, "session"));
  EXPECT_GT(s.number(kSimulator, "steps answered"), 0.0);
  EXPECT_GT(s.number(kSimulator, "waiting s"), 0.0);

  // The run's status.
  EXPECT_EQ(s.at(kTraining).hardware_id, "ppos on InvertedPendulum");
  EXPECT_EQ(s.value(kTraining, "budget"), "10000000");
  EXPECT_EQ(s.value(kTraining, "budget unit"), "env_steps");
  EXPECT_GT(s.number(kTraining, "budget used"), 0.0);
  EXPECT_GT(s.number(kTraining, "time to budget s"), 0.0);
  EXPECT_GT(s.number(kTraining, "updates s"), 0.0);
  EXPECT_GT(s.number(kTraining, "evaluations s"), 0.0);
  double shares = 0.0;
  for (const char* key : {"simulator wait %", "acting %", "updates %", "evaluations %"}) {
    shares += s.number(kTraining, key);
  }
  EXPECT_NEAR(shares, 100.0, 0.5);
}

TEST(Diagnostics, APausedSimulatorOrTrainerIsAWarningOfTheOther) {
  const int sim = ppos::test::node_pid("/ppos_sim");
  const int trainer = ppos::test::node_pid("/ppos_trainer");
  ASSERT_GT(sim, 0);
  ASSERT_GT(trainer, 0);
  Statuses s;
  ASSERT_TRUE(spin_until([&] { return s.level_is(kSimulator, DiagnosticStatus::OK); }, 30.0))
      << describe(s, kSimulator);
  {
    Paused paused(sim);  // stall_warning is 2 s
    EXPECT_TRUE(spin_until([&] { return s.level_is(kSimulator, DiagnosticStatus::WARN); }, 10.0))
        << describe(s, kSimulator);
    EXPECT_NE(s.at(kSimulator).message.find("no observation"), std::string::npos)
        << s.at(kSimulator).message;
    EXPECT_EQ(s.at(kTraining).level, DiagnosticStatus::OK) << describe(s, kTraining);
  }
  EXPECT_TRUE(spin_until([&] { return s.level_is(kSimulator, DiagnosticStatus::OK); }, 10.0))
      << describe(s, kSimulator);

  s.forget();
  ASSERT_TRUE(spin_until([&] { return s.level_is(kSimulation, DiagnosticStatus::OK); }, 10.0))
      << describe(s, kSimulation);
  {
    Paused paused(trainer);  // the simulator's diagnostic_stall is 2 s
    EXPECT_TRUE(spin_until([&] { return s.level_is(kSimulation, DiagnosticStatus::WARN); }, 10.0))
        << describe(s, kSimulation);
    EXPECT_NE(s.at(kSimulation).message.find("no action"), std::string::npos)
        << s.at(kSimulation).message;
  }
  EXPECT_TRUE(spin_until([&] { return s.level_is(kSimulation, DiagnosticStatus::OK); }, 10.0))
      << describe(s, kSimulation);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_diagnostics");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
