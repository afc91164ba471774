// The parameter checks of the ROS wrappers (src/ros/parameters.cpp), without a roscore: unknown
// keys with the closest known one, writable checkpoint paths, settings that a resume refuses.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "ppos/ros/parameters.hpp"

using namespace ppos::nodes;
namespace fs = std::filesystem;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

std::set<std::string> config_keys() {
  const auto keys = ppos::core::PpoConfig::keys();
  return {keys.begin(), keys.end()};
}

TEST(CheckKnownParameters, AcceptsKnownKeysAndOtherNamespaces) {
  const std::vector<std::string> names = {"/ppos_trainer/learning_rate", "/ppos_trainer/seed",
                                          "/ppos_sim/learnig_rate", "/ppos_trainer_b/x",
                                          "/rosdistro"};
  EXPECT_NO_THROW(check_known_parameters("/ppos_trainer", names, config_keys()));
}

TEST(CheckKnownParameters, NamesEveryUnknownKeyAndItsClosestKnownOne) {
  const std::vector<std::string> names = {"/ppos_trainer/learnig_rate", "/ppos_trainer/eps",
                                          "/ppos_trainer/repat", "/ppos_trainer/nested/key"};
  const std::string error =
      error_of([&] { check_known_parameters("/ppos_trainer", names, config_keys()); });
  EXPECT_NE(error.find("unknown parameter '/ppos_trainer/learnig_rate' (did you mean "
                       "'learning_rate'?)"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("'/ppos_trainer/repat' (did you mean 'repeat'?)"), std::string::npos)
      << error;
  EXPECT_NE(error.find("'/ppos_trainer/nested/key'"), std::string::npos) << error;
  EXPECT_EQ(error.find("/ppos_trainer/eps'"), std::string::npos) << error;
}

TEST(CheckKnownParameters, ANestedNameCountsAsItsFirstPart) {
  std::set<std::string> known = config_keys();
  known.insert("extra");
  EXPECT_NO_THROW(
      check_known_parameters("/ns/node/", {"/ns/node/extra/a", "/ns/node/extra/b"}, known));
}

class WritableFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ppos_writable_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(WritableFile, ADirectoryIsRefusedByName) {
  const std::string error = error_of([&] { check_writable_file(dir_.string(), "parameter 'x'"); });
  EXPECT_NE(error.find("parameter 'x': '" + dir_.string() + "' is a directory"), std::string::npos)
      << error;
}

TEST_F(WritableFile, ADirectoryThatCannotBeCreatedIsRefused) {
  const std::string file = (dir_ / "plain_file").string();
  std::ofstream(file) << "x";
  const std::string error =
      error_of([&] { check_writable_file(file + "/sub/agent.ckpt", "checkpoint"); });
  EXPECT_NE(error.find("its directory cannot be created"), std::string::npos) << error;
}

TEST_F(WritableFile, AWritablePathPassesAndLeavesNothingBehind) {
  const fs::path path = dir_ / "new_dir" / "agent.ckpt";
  EXPECT_NO_THROW(check_writable_file(path.string(), "checkpoint"));
  EXPECT_TRUE(fs::is_directory(path.parent_path()));  // created for the run
  EXPECT_TRUE(fs::is_empty(path.parent_path()));      // the probe is gone, no checkpoint yet
  std::ofstream(path.string()) << "old";              // an existing file is left as it is
  EXPECT_NO_THROW(check_writable_file(path.string(), "checkpoint"));
  std::string content;
  std::ifstream(path.string()) >> content;
  EXPECT_EQ(content, "old");
}

TEST(ResumeConflicts, TheCheckpointsOwnValuesAndDefaultAlphaAreNoConflict) {
  ppos::core::PpoConfig saved;
  saved.method = ppos::core::ClipMethod::kPporb;
  saved.seed = 3;
  saved.alpha = "0.3";
  saved.learning_rate = 1e-3;
  const auto conflicts =
      resume_conflicts(saved,
                       {{"method", "pporb"},
                        {"seed", "3"},
                        {"alpha", "default"},
                        {"learning_rate", "0.001"},
                        {"total_steps", "999999"},  // a new budget is no conflict
                        {"num_envs", "4"}},
                       17);
  EXPECT_TRUE(conflicts.empty()) << conflicts.front();
  EXPECT_TRUE(resume_conflicts(saved, {{"alpha", "0.30"}}, 17).empty());  // the same number
}

TEST(ResumeConflicts, NamesEachDifferingSetting) {
  ppos::core::PpoConfig saved;  // ppos, seed 0, alpha auto
  const auto conflicts = resume_conflicts(
      saved, {{"method", "ppo"}, {"seed", "1"}, {"alpha", "0.5"}, {"eps", "0.2"}}, 17);
  ASSERT_EQ(conflicts.size(), 3u);
  EXPECT_EQ(conflicts[0], "alpha: checkpoint auto, parameter 0.5");
  EXPECT_EQ(conflicts[1], "method: checkpoint ppos, parameter ppo");
  EXPECT_EQ(conflicts[2], "seed: checkpoint 0, parameter 1");
  // "auto" is the number the rule gives for the observation size.
  EXPECT_TRUE(resume_conflicts(saved, {{"alpha", "auto"}}, 17).empty());
  EXPECT_EQ(resume_conflicts(saved, {{"alpha", "0.3"}}, 17).size(), 1u);
}

TEST(ResumeConflicts, AValueThatDoesNotParseIsAnError) {
  EXPECT_THROW(resume_conflicts(ppos::core::PpoConfig{}, {{"method", "sgd"}}, 17),
               std::invalid_argument);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
