// Task file errors: each names the file, the line (and column) and what is wrong, with the
// closest known key or model name; and the task search path.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "ppos/envs/described_task.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/taskfile/task_file.hpp"
#include "ppos/taskfile/task_search.hpp"
#include "task_file_support.hpp"

namespace ppos::taskfile {
namespace {

using testing_support::task_file;
using testing_support::write_task_file;

// A valid HalfCheetah-like file whose lines the tests change.
const char* const kBase =
    "name: Base\n"                                             // 1
    "model: MODELS/half_cheetah.xml\n"                         // 2
    "frame_skip: 5\n"                                          // 3
    "observation:\n"                                           // 4
    "  - qpos: all\n"                                          // 5
    "    exclude: [rootx]\n"                                   // 6
    "  - qvel: [bthigh, bshin]\n"                              // 7
    "action: all\n"                                            // 8
    "reward:\n"                                                // 9
    "  - {name: forward, forward_velocity: rootx}\n"           // 10
    "  - {name: ctrl, control_squared: all, weight: -0.1}\n";  // 11

std::string replaced(const std::string& from, const std::string& to) {
  std::string text = kBase;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  return text;
}

/// The message of the error that building the task of `text` raises ("" if none).
std::string error_of(const std::string& text) {
  const std::string path = write_task_file("ppos_error_case.yaml", text);
  try {
    envs::make_task(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

void expect_contains(const std::string& message, const std::string& part) {
  EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

TEST(TaskFileErrors, TheBaseFileIsValid) {
  EXPECT_EQ(error_of(kBase), "");
  const auto task = envs::make_task(write_task_file("ppos_base.yaml", kBase));
  EXPECT_EQ(task->name(), "Base");
  EXPECT_EQ(task->obs_dim(), 8 + 2);
}

TEST(TaskFileErrors, AMisspelledJointNamesFileLineAndClosestName) {
  const std::string m = error_of(replaced("qvel: [bthigh, bshin]", "qvel: [bthigh, bshinn]"));
  expect_contains(m, "ppos_error_case.yaml:7:");
  expect_contains(m, "no joint 'bshinn'");
  expect_contains(m, "half_cheetah.xml");
  expect_contains(m, "(closest: 'bshin')");
  const std::string r = error_of(replaced("forward_velocity: rootx", "forward_velocity: rootxx"));
  expect_contains(r, "ppos_error_case.yaml:10:");
  expect_contains(r, "'rootxx'");
  expect_contains(r, "closest: 'rootx'");
  const std::string e = error_of(replaced("exclude: [rootx]", "exclude: [roots]"));
  expect_contains(e, ":5:");  // the term
  expect_contains(e, "closest: 'rootx'");
}

TEST(TaskFileErrors, AnUnknownKeyNamesTheClosestKey) {
  const std::string top = error_of(replaced("reward:", "rewards:"));
  expect_contains(top, "ppos_error_case.yaml:9:1: task file: unknown key 'rewards'");
  expect_contains(top, "did you mean 'reward'?");
  const std::string term = error_of(replaced("forward_velocity: rootx", "forward_velocty: rootx"));
  expect_contains(term, ":10:");
  expect_contains(term, "unknown key 'forward_velocty' (did you mean 'forward_velocity'?)");
  const std::string obs = error_of(replaced("  - qvel: [bthigh", "  - qvell: [bthigh"));
  expect_contains(obs, ":7:5: observation term: unknown key 'qvell' (did you mean 'qvel'?)");
}

TEST(TaskFileErrors, BadValuesAreNamedWithTheirPosition) {
  expect_contains(error_of(replaced("frame_skip: 5", "frame_skip: five")),
                  ":3:13: frame_skip: expected an integer, got 'five'");
  expect_contains(error_of(replaced("frame_skip: 5", "frame_skip: 0")),
                  ":3:13: frame_skip must be >= 1");
  expect_contains(error_of(replaced("weight: -0.1", "weight: [1, 2]")),
                  ":11:48: weight: expected a number, got a list");
  expect_contains(error_of(replaced("  - {name: ctrl", "  - {name: ctrl, transform: cos")),
                  "unknown key 'transform'");
  expect_contains(error_of(replaced("reward:\n", "reward:\n  - {name: up}\n")),
                  ":10:5: reward term: give exactly one of alive,");
  expect_contains(error_of(std::string(kBase) + "frame_skip: 3\n"), "'frame_skip' is given twice");
}

TEST(TaskFileErrors, YamlSyntaxErrorsHaveTheirPosition) {
  const std::string m = error_of(replaced("  - qpos: all\n", "  - qpos: [all\n"));
  expect_contains(m, "ppos_error_case.yaml:");
  EXPECT_EQ(m.find("ppos_error_case.yaml:1:"), std::string::npos) << m;  // not the file's start
}

TEST(TaskFileErrors, TheModelMustExistAndAgreeWithTheTask) {
  expect_contains(error_of(replaced("MODELS/half_cheetah.xml", "nope.xml")),
                  ":2:8: model 'nope.xml' not found");
  expect_contains(
      error_of(replaced("qvel: [bthigh, bshin]", "qvel: [bthigh, bshin]\n    scale: [1, 2, 3]")),
      "scale has 3 values; the qvel term has 2 entries (give 1 or 2)");
  expect_contains(error_of(replaced("  - qpos: all\n    exclude: [rootx]",
                                    "  - qpos: [rootz]\n    transform: cos")),
                  "a cos or sin transform needs hinge joints; 'rootz' is not one");
  expect_contains(error_of(replaced("action: all", "action: [bthigh, fthigh]")),
                  "action entry 1 is actuator 'fthigh', the model's actuator 1 is 'bshin'");
  expect_contains(error_of(replaced("action: all", "action: [bthig]")),
                  ":8:9: no actuator 'bthig' in model");
  // HalfCheetah's bodies and joints share names: a forward velocity must say which.
  expect_contains(error_of(replaced("forward_velocity: rootx", "forward_velocity: bthigh")),
                  "'bthigh' is a joint and a body or site");
  EXPECT_EQ(error_of(replaced("forward_velocity: rootx", "forward_velocity: body:torso")), "");
}

TEST(TaskFileErrors, AUrdfWithoutActuatorsIsRefusedByName) {
  // MuJoCo compiles URDF itself, but a URDF carries no actuators: such a model cannot be a task.
  const std::string urdf = testing::TempDir() + "/ppos_arm.urdf";
  std::ofstream(urdf) << "<robot name='arm'><link name='base'><inertial><mass value='1'/>"
                         "<inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/>"
                         "</inertial></link><link name='arm'><inertial><mass value='0.5'/>"
                         "<inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/>"
                         "</inertial></link><joint name='shoulder' type='revolute'>"
                         "<parent link='base'/><child link='arm'/><axis xyz='0 0 1'/>"
                         "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>";
  const std::string m = error_of(
      "model: " + urdf + "\nobservation:\n  - qpos: [shoulder]\nreward:\n  - {alive: true}\n");
  expect_contains(m, "ppos_arm.urdf' has no actuators");
}

TEST(TaskSearch, NamesAreFoundInThePathAndUnknownOnesGetTheClosest) {
  const std::string dir = testing::TempDir() + "/ppos_task_path";
  std::filesystem::create_directories(dir);
  std::string text = kBase;
  text.replace(text.find("MODELS/"), 7, std::string(PPOS_TEST_MODEL_DIR) + "/");
  std::ofstream(dir + "/MyCheetah.yaml") << text;
  ::setenv("PPOS_TASK_PATH", ("/nonexistent:" + dir).c_str(), 1);
  EXPECT_EQ(task_search_path().front(), "/nonexistent");
  const envs::TaskSource source = envs::find_task("MyCheetah");
  EXPECT_EQ(source.reference, "MyCheetah");  // a name stays a name
  EXPECT_EQ(source.name, "Base");
  const std::vector<std::string> names = task_file_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "CartPoleSwingUp"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "MyCheetah"), names.end());
  try {
    envs::make_task("CartPoleSwingUpp");
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    expect_contains(e.what(), "unknown task 'CartPoleSwingUpp' (did you mean 'CartPoleSwingUp'?)");
    expect_contains(e.what(), "HalfCheetah");  // the C++ tasks
    expect_contains(e.what(), "MyCheetah");    // and the task files
  }
  ::unsetenv("PPOS_TASK_PATH");
  EXPECT_THROW(envs::find_task("MyCheetah"), std::invalid_argument);
  // A path is taken as such, and named absolutely.
  const envs::TaskSource by_path = envs::find_task(dir + "/../ppos_task_path/MyCheetah.yaml");
  EXPECT_EQ(by_path.reference,
            std::filesystem::path(dir + "/MyCheetah.yaml").lexically_normal().string());
  try {
    envs::find_task("no/such/task.yaml");
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    expect_contains(e.what(), "task file 'no/such/task.yaml' not found");
  }
}

TEST(TaskSearch, RegisteredNamesStayTheCppTasks) {
  const auto cpp = envs::make_task("HalfCheetah");
  EXPECT_EQ(dynamic_cast<const envs::DescribedTask*>(cpp.get()), nullptr);
  const auto file = envs::make_task(task_file("HalfCheetah.yaml"));
  EXPECT_NE(dynamic_cast<const envs::DescribedTask*>(file.get()), nullptr);
}

TEST(TaskFile, EveryShippedTaskFileLoads) {
  for (const std::string& name : task_file_names()) {
    SCOPED_TRACE(name);
    const auto task = envs::make_task(task_file(name + ".yaml"));
    EXPECT_EQ(task->name(), name);
    std::vector<double> obs(static_cast<std::size_t>(task->obs_dim()));
    task->reset(obs.data());
    const std::vector<double> zero(static_cast<std::size_t>(task->act_dim()), 0.0);
    for (int t = 0; t < 20; ++t) task->step(zero.data(), task->act_dim(), obs.data());
    for (double v : obs) EXPECT_TRUE(std::isfinite(v));
  }
}

}  // namespace
}  // namespace ppos::taskfile
