#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ppos/analysis/analysis_options.hpp"
#include "ppos/analysis/analysis_pipeline.hpp"
#include "test_support.hpp"

namespace ppos::analysis {
namespace {

using test_support::TempDir;

AnalysisOptions parse(std::vector<const char*> args) {
  args.insert(args.begin(), "ppos_analyze");
  return parse_command_line(static_cast<int>(args.size()), args.data());
}

TEST(CommandLine, OptionsAndDefaults) {
  const AnalysisOptions defaults = parse({"a.bag"});
  EXPECT_EQ(defaults.out_dir, "ppos_analysis");
  EXPECT_EQ(defaults.window, 50u);
  EXPECT_EQ(defaults.bins, 100u);
  EXPECT_TRUE(defaults.figures);
  const AnalysisOptions o =
      parse({"--window", "3", "--out=res", "a.bag", "--bins", "20", "--no-figures", "b.bag"});
  EXPECT_EQ(o.window, 3u);
  EXPECT_EQ(o.out_dir, "res");
  EXPECT_EQ(o.bins, 20u);
  EXPECT_FALSE(o.figures);
  EXPECT_EQ(o.bags, (std::vector<std::string>{"a.bag", "b.bag"}));
  EXPECT_THROW(parse({"--window", "0", "a.bag"}), UsageError);
  EXPECT_THROW(parse({"--window", "-3", "a.bag"}), UsageError);
  EXPECT_THROW(parse({"--window"}), UsageError);
  EXPECT_THROW(parse({"--frobnicate", "a.bag"}), UsageError);
  EXPECT_THROW(parse({}), UsageError);
  EXPECT_THROW(parse({"--help"}), HelpRequested);
  EXPECT_EQ(defaults.x_axis, XAxis::kEnvSteps);
  EXPECT_EQ(parse({"--x", "gradient_steps", "a.bag"}).x_axis, XAxis::kGradientSteps);
  EXPECT_EQ(parse({"--x=env_steps", "a.bag"}).x_axis, XAxis::kEnvSteps);
  EXPECT_THROW(parse({"--x", "updates", "a.bag"}), UsageError);
  EXPECT_TRUE(defaults.test_episodes.empty());
  EXPECT_EQ(parse({"--test-episodes", "2", "a.bag"}).test_episodes,
            (std::map<std::string, std::size_t>{{"", 2}}));
  EXPECT_EQ(parse({"--test-episodes", "Reacher=3", "--test-episodes=1", "a.bag"}).test_episodes,
            (std::map<std::string, std::size_t>{{"", 1}, {"Reacher", 3}}));
  EXPECT_THROW(parse({"--test-episodes", "0", "a.bag"}), UsageError);
  EXPECT_THROW(parse({"--test-episodes", "Reacher=0", "a.bag"}), UsageError);
  EXPECT_THROW(parse({"--test-episodes", "=2", "a.bag"}), UsageError);
  EXPECT_THROW(parse({"--test-episodes", "2", "--test-episodes", "3", "a.bag"}), UsageError);
  EXPECT_EQ(parse({"--", "--odd-name.bag"}).bags, (std::vector<std::string>{"--odd-name.bag"}));
  // The usage text names every file the analysis writes.
  for (const char* file : {"table1.md", "comparison.md", "paired_tests.md", "cell_bootstrap.csv",
                           "readings.md", "claims.md", "figures/"}) {
    EXPECT_NE(usage_text().find(file), std::string::npos) << file;
  }
}

TEST(Pipeline, BadInputsAreReportedAndTheOthersStillAnalysed) {
  TempDir dir;
  std::vector<std::string> bags = test_support::write_hand_computed_bags(dir);
  const std::string junk = dir.file("junk.bag");
  std::ofstream(junk) << "junk";
  bags.insert(bags.begin() + 2, junk);

  AnalysisOptions options;
  options.bags = bags;
  options.out_dir = dir.file("analysis");
  options.window = 3;
  options.figures = false;
  std::ostringstream out, err;
  EXPECT_EQ(run_analysis(options, out, err), 1);
  // The table of the five good bags, hand-computed in write_hand_computed_bags().
  EXPECT_EQ(out.str().rfind(test_support::hand_computed_table1(), 0), 0u) << out.str();
  EXPECT_NE(err.str().find("ppos_analyze: error: " + junk + ": not a rosbag file"),
            std::string::npos)
      << err.str();
  for (const char* file : {"table1.md", "table1.csv", "run_scores.csv",
                           "aggregate/HalfCheetah_ppos_alpha0.3_evaluation_return.csv",
                           "runs/Ant_ppos_alpha0.2_seed1_updates.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/" + file)) << file;
  }
  EXPECT_EQ(test_support::read_file(options.out_dir + "/table1.md"),
            test_support::hand_computed_table1());
  for (const char* file : {"paired_tests.md", "paired_tests.csv", "alpha_rule.md", "alpha_rule.csv",
                           "cell_bootstrap.csv", "readings.md", "readings.csv", "claims.md",
                           "claims.csv", "aggregate/HalfCheetah_ppo_entropy_seeds.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/" + file)) << file;
  }
  // HalfCheetah, seeds 1 and 2: PPOS scores 10 and 14, PPO 5 and 7; d = 5, 7: t = 6 on 1 dof,
  // p = 1 - 2 atan(6) / pi = 0.10514 (scipy.stats.ttest_rel), 95% interval 6 -/+ 12.706; one
  // test, so Holm leaves p alone; two pairs give no g.
  EXPECT_NE(test_support::read_file(options.out_dir + "/paired_tests.md")
                .find("| HalfCheetah | PPOS − PPO | 2 | 6.000 [-6.706, 18.71] | 6.000 | 1.000 | "
                      "0.1051 | 0.1051 | — |\n"),
            std::string::npos);
  EXPECT_NE(test_support::read_file(options.out_dir + "/readings.md")
                .find("| test returns, 3 evaluations (epochs) around the best; std n | "
                      "3.000 ± 0 (n=1) |\n"),
            std::string::npos)
      << test_support::read_file(options.out_dir + "/readings.md");

  // The good bags alone: exit status 0, nothing on the error stream.
  options.bags.erase(options.bags.begin() + 2);
  std::ostringstream out2, err2;
  EXPECT_EQ(run_analysis(options, out2, err2), 0);
  EXPECT_EQ(err2.str(), "");
}

TEST(Pipeline, TruncatedBagIsAnalysedWithAWarning) {
  TempDir dir;
  test_support::RunSpec spec;
  spec.eval_returns = test_support::ramp(30);
  const std::string whole = dir.file("whole.bag");
  test_support::write_training_bag(whole, spec, 2048);
  const std::string cut = dir.file("cut.bag");
  test_support::copy_prefix(whole, cut, 0.7);

  AnalysisOptions options;
  options.bags = {cut};
  options.out_dir = dir.file("analysis");
  options.figures = false;
  std::ostringstream out, err;
  EXPECT_EQ(run_analysis(options, out, err), 0);
  EXPECT_NE(err.str().find("ppos_analyze: warning: " + cut + ": rosbag cannot read it"),
            std::string::npos)
      << err.str();
  // Fewer evaluations than the 30 written, each the ramp's value.
  const std::string csv = test_support::read_file(
      options.out_dir + "/runs/HalfCheetah_ppos_alpha0.3_seed1_evaluations.csv");
  const auto lines = static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n'));
  EXPECT_GT(lines, 5u);
  EXPECT_LT(lines, 31u);
  EXPECT_NE(out.str().find("| HalfCheetah | 17 | 6 | — | — |"), std::string::npos) << out.str();
}

TEST(Pipeline, NothingReadableIsAFailure) {
  TempDir dir;
  AnalysisOptions options;
  options.bags = {dir.file("missing.bag")};
  options.out_dir = dir.file("analysis");
  std::ostringstream out, err;
  EXPECT_EQ(run_analysis(options, out, err), 1);
  EXPECT_NE(err.str().find(dir.file("missing.bag") + ": no such file"), std::string::npos);
  EXPECT_NE(err.str().find("no bag could be analysed"), std::string::npos);
}

}  // namespace
}  // namespace ppos::analysis
