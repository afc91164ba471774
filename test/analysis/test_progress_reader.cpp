// A run's progress file (training::ProgressFile) read back as a RunRecord: the numbers Table 1 is
// built from come back exactly, the per-update series to their written precision, and a file
// that is cut, not a progress file, malformed or hostile is an error naming the file and line.

#include <gtest/gtest.h>

#include <fstream>

#include "ppos/analysis/bag_reader.hpp"
#include "ppos/analysis/progress_reader.hpp"
#include "ppos/training/progress_file.hpp"
#include "ppos/training/training_run.hpp"
#include "test_support.hpp"

using namespace ppos;
using ppos::analysis::test_support::TempDir;

namespace {

const std::vector<std::string> kIdentity = {"task: Reacher",
                                            "method: pporb",
                                            "alpha: 0.29999999999999999",
                                            "alpha_setting: 0.3",
                                            "seed: 7",
                                            "total_steps: 250000",
                                            "budget_unit: gradient_steps",
                                            "obs_dim: 11",
                                            "act_dim: 2",
                                            "num_envs: 8",
                                            "ppos_version: 0.1.0",
                                            "test_policy: stochastic",
                                            "config.eps: 0.20000000000000001",
                                            "config.seed: 7"};

void write_run(const std::string& path) {
  training::ProgressFile file(path, kIdentity, 0, 0);
  training::RunTimes times;
  times.simulator = 1.5;
  for (long u = 1; u <= 3; ++u) {
    core::UpdateStats s;
    s.update_index = u;
    s.env_steps = 800 * u;
    s.gradient_steps = 12 * u;
    s.samples = 800;
    s.minibatches = 12;
    s.entropy = 2.8378770664093453 - 0.01 * static_cast<double>(u);
    s.clip_fraction = 0.125;
    s.max_ratio_deviation = 0.7071067811865476;
    file.add_update(s, 12345.6, 0.05, times, training::EpisodeWindow{16, -1600.0 / 3.0, 800.0});
  }
  for (long epoch = 1; epoch <= 2; ++epoch) {
    evaluation::EvaluationResult r =
        evaluation::summarize_episodes({-4.123456789012345, -3.9 - 1e-15 * epoch}, {50, 50});
    file.add_evaluation(epoch, 1200 * epoch, 18 * epoch, r);
  }
}

}  // namespace

TEST(ProgressReader, ReadsBackTheIdentityEveryEvaluationExactlyAndEveryUpdate) {
  TempDir dir;
  const std::string path = dir.path() + "/run.progress.csv";
  write_run(path);
  EXPECT_TRUE(analysis::is_progress_file(path));
  const analysis::RunRecord run = analysis::read_progress_record(path);
  EXPECT_EQ(run.identity.task, "Reacher");
  EXPECT_EQ(run.identity.method, "pporb");
  EXPECT_EQ(run.identity.alpha, 0.3);
  EXPECT_EQ(run.identity.seed, 7u);
  EXPECT_EQ(run.identity.budget_unit, "gradient_steps");
  EXPECT_EQ(run.identity.obs_dim, 11u);
  EXPECT_EQ(run.identity.eps, 0.2);
  EXPECT_EQ(run.identity.config, "eps = 0.20000000000000001\nseed = 7\n");
  ASSERT_EQ(run.evaluations.size(), 2u);
  EXPECT_EQ(run.evaluations[1].epoch, 2u);
  EXPECT_EQ(run.evaluations[1].env_steps, 2400u);
  EXPECT_EQ(run.evaluations[1].returns,
            (std::vector<double>{-4.123456789012345, -3.9 - 2e-15}));  // bit for bit
  EXPECT_EQ(run.evaluations[1].mean_return, (-4.123456789012345 + (-3.9 - 2e-15)) / 2.0);
  ASSERT_EQ(run.updates.size(), 3u);
  EXPECT_EQ(run.updates[2].update, 3u);
  EXPECT_EQ(run.updates[2].gradient_steps, 36u);
  EXPECT_NEAR(run.updates[2].entropy, 2.8078770664093453, 1e-5);
  EXPECT_NEAR(run.updates[2].max_ratio_deviation, 0.7071067811865476, 1e-6);
  EXPECT_TRUE(run.episodes.empty());
  // The training returns of the update rows: 16 episodes, return sum -1600/3 written exactly.
  ASSERT_EQ(run.training_returns.size(), 3u);
  EXPECT_EQ(run.training_returns[2].update, 3u);
  EXPECT_EQ(run.training_returns[2].env_steps, 2400u);
  EXPECT_EQ(run.training_returns[2].episodes, 16u);
  EXPECT_EQ(run.training_returns[2].mean_return, -1600.0 / 3.0 / 16.0);
  EXPECT_EQ(run.training_returns[2].mean_length, 50.0);
  EXPECT_TRUE(run.warnings.empty());
}

TEST(ProgressReader, ACutLastLineIsLeftOutWithAWarning) {
  TempDir dir;
  const std::string path = dir.path() + "/run.progress.csv";
  write_run(path);
  std::ofstream(path, std::ios::app) << "evaluation,,3,3600,54,,";
  const analysis::RunRecord run = analysis::read_progress_record(path);
  EXPECT_EQ(run.evaluations.size(), 2u);
  ASSERT_EQ(run.warnings.size(), 1u);
  EXPECT_NE(run.warnings[0].find("cut"), std::string::npos);
}

TEST(ProgressReader, BadFilesAreErrorsNamingTheFileAndTheLine) {
  TempDir dir;
  const auto error_of = [&](const std::string& text) -> std::string {
    const std::string path = dir.path() + "/bad.csv";
    std::ofstream(path, std::ios::trunc) << text;
    try {
      analysis::read_progress_record(path);
    } catch (const analysis::BagReadError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("a,b,c\n1,2,3\n").find("not a ppos progress file"), std::string::npos);
  const std::string good = [&] {
    write_run(dir.path() + "/good.csv");
    std::ifstream in(dir.path() + "/good.csv");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  EXPECT_NE(error_of(good + "update,4,,1\n").find("columns"), std::string::npos);
  std::string no_number = good;
  no_number.replace(no_number.find("-4.123456789012345"), 3, "abc");
  EXPECT_NE(error_of(no_number).find("is not a number"), std::string::npos);
  const std::string header_only = good.substr(0, good.find("\nupdate,") + 1);
  EXPECT_NE(error_of(header_only).find("no evaluation row"), std::string::npos);
  // A hostile line of 8 MB: refused by its length, not parsed.
  EXPECT_NE(
      error_of(good + "evaluation,,3," + std::string(8 << 20, '1') + "\n").find("longer than"),
      std::string::npos);
}
