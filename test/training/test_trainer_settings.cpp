// The trainer's settings table: every setting checked as it is read (the message names it),
// the reference documentation generated from it and kept in docs/, ppos_train's help listing
// every flag, and make_run() refusing an earlier run's checkpoint in the words of its caller.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>
#include <string>

#include "ppos/training/train_command_line.hpp"
#include "ppos/training/trainer_settings.hpp"

using namespace ppos;
using training::TrainerSettings;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TrainerSettings, EveryValueIsCheckedWhereItIsReadAndTheMessageNamesIt) {
  TrainerSettings s;
  EXPECT_EQ(error_of([&] { s.set("epochs", "-1", "parameter '/t/epochs'"); }),
            "parameter '/t/epochs' must be >= 0, got -1");
  EXPECT_EQ(error_of([&] { s.set("test_threads", "0", "--test-threads"); }),
            "--test-threads must be >= 1, got 0");
  EXPECT_EQ(error_of([&] { s.set("epochs", "ten", "--epochs"); }),
            "--epochs must be an integer, got 'ten'");
  EXPECT_EQ(error_of([&] { s.set("stall_warning", "0", "parameter '/t/stall_warning'"); }),
            "parameter '/t/stall_warning' must be > 0, got 0");
  EXPECT_EQ(error_of([&] { s.set("epoch_counting", "each", "--epoch-counting"); }),
            "--epoch-counting must be run or per_epoch, got 'each'");
  EXPECT_EQ(error_of([&] { s.set("preset", "fast", "--preset"); }),
            "--preset must be default or paper, got 'fast'");
  EXPECT_NE(error_of([&] { s.set("epoch", "3", "x"); }).find("did you mean 'epochs'"),
            std::string::npos);
  EXPECT_FALSE(s.given("epochs"));
  s.set("epochs", "7", "--epochs");
  s.set("sims", "a,b", "parameter 'sims'");
  s.set("resume", "true", "--resume");
  EXPECT_EQ(s.epochs, 7);
  EXPECT_EQ(s.sims, (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(s.resume);
  EXPECT_TRUE(s.given("epochs"));
  EXPECT_EQ(TrainerSettings().schedule().epochs, 100);  // the defaults are the table's
}

TEST(TrainerSettings, TheNodesParametersAndPposTrainsFlagsComeFromTheTable) {
  const std::set<std::string> node = TrainerSettings::keys(training::kNodeParameter);
  for (const char* key :
       {"sim", "sims", "sim_timeout", "checkpoint", "checkpoint_every", "episode_bag", "bag",
        "record_every", "shutdown_when_done", "stall_warning", "lockstep_cpu", "diagnostic_period",
        "alpha_ppos", "alpha_pporb", "epochs", "test_episodes", "num_threads"}) {
    EXPECT_TRUE(node.count(key)) << key;
  }
  EXPECT_FALSE(node.count("preset"));  // ppos_train's only
  std::set<std::string> flags;
  const std::string usage = training::train_usage();
  for (const training::TrainerSettingField& f : TrainerSettings::fields()) {
    if (f.flag.empty()) continue;
    EXPECT_TRUE(flags.insert(f.flag).second) << f.flag << " twice";
    EXPECT_NE(usage.find("  " + f.flag + " "), std::string::npos) << f.flag;
    EXPECT_EQ(TrainerSettings::of_flag(f.flag), &f);
  }
  EXPECT_TRUE(flags.count("--epochs") && flags.count("--bag") && flags.count("--episode-bag"));
  EXPECT_EQ(TrainerSettings::of_flag("--sim"), nullptr);  // the node's only
}

TEST(TrainerSettings, TheReferenceDocumentationIsTheTables) {
  std::ifstream in(std::string(PPOS_SOURCE_DIR) + "/docs/trainer_settings.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(doc, TrainerSettings::reference())
      << "docs/trainer_settings.md is out of date: devel/lib/ppos/ppos_train --settings > "
         "docs/trainer_settings.md";
}

TEST(TrainerSettings, MakeRunRefusesAnEarlierRunsCheckpointInItsCallersWords) {
  const std::string path = ::testing::TempDir() + "trainer_settings_existing.ckpt";
  std::ofstream(path) << "an earlier run's";
  TrainerSettings s;
  s.checkpoint = path;
  s.epochs = 0;
  training::RunSource source;
  source.sim.task = "InvertedPendulum";
  source.sim.obs_dim = 4;
  source.sim.act_dim = 1;
  source.sim.num_envs = 2;
  source.sim.action_low = {-3.0};
  source.sim.action_high = {3.0};
  source.num_envs = 2;
  source.log_name = "test";
  training::SettingNames names;
  names.what = [](const std::string& key) { return "--" + key; };
  names.how = [](const std::string& key, const std::string& value) { return key + ":=" + value; };
  const std::string error = error_of([&] { make_run(s, source, names, {}); });
  EXPECT_NE(error.find("resume:=true continues it, overwrite:=true replaces it"), std::string::npos)
      << error;
  source.config = {{"repeat", "-3"}};
  s.overwrite = true;
  EXPECT_NE(error_of([&] { make_run(s, source, names, {}); }).find("repeat"), std::string::npos);
  source.config = {{"repeat", "3"}, {"rollout_steps", "16"}};
  s.progress = ::testing::TempDir() + "trainer_settings.progress.csv";
  std::unique_ptr<training::TrainingRun> run = make_run(s, source, names, {});
  EXPECT_EQ(run->agent().config().repeat, 3);
  EXPECT_EQ(run->agent().config().rollout_steps, 16);
  EXPECT_EQ(run->agent().num_envs(), 2);
  std::filesystem::remove(path);
  std::filesystem::remove(s.progress);
}
