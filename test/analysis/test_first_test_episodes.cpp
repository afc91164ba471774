// ppos_analyze --test-episodes K: a run recorded with N test episodes per evaluation scored as a
// run of K <= N would have been, exactly; refused where the first K are not such a run's.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "ppos/analysis/analysis_options.hpp"
#include "ppos/analysis/analysis_pipeline.hpp"
#include "ppos/analysis/first_test_episodes.hpp"
#include "ppos/analysis/progress_reader.hpp"
#include "ppos/training/progress_file.hpp"
#include "ppos/training/training_run.hpp"
#include "test_support.hpp"

using namespace ppos;
using ppos::analysis::test_support::TempDir;

namespace {

/// A HalfCheetah progress file of 60 evaluations, each of `episodes` of the returns below
/// (evaluation e, episode i: 10 e + 100 i, and a peak at epoch 40 in episode 0 only), played by
/// the `policy` test policy.
void write_run(const std::string& path, std::size_t episodes, const std::string& policy,
               std::uint64_t seed) {
  const std::vector<std::string> identity = {"task: HalfCheetah",
                                             "method: ppos",
                                             "alpha: 0.29999999999999999",
                                             "alpha_setting: default",
                                             "seed: " + std::to_string(seed),
                                             "total_steps: 60000",
                                             "budget_unit: env_steps",
                                             "obs_dim: 17",
                                             "act_dim: 6",
                                             "num_envs: 8",
                                             "ppos_version: 0.1.0",
                                             "test_policy: " + policy,
                                             "test_episodes: " + std::to_string(episodes),
                                             "config.eps: 0.20000000000000001",
                                             "config.seed: " + std::to_string(seed)};
  training::ProgressFile file(path, identity, 0, 0);
  for (long epoch = 1; epoch <= 60; ++epoch) {
    core::UpdateStats s;
    s.update_index = epoch;
    s.env_steps = 1000 * epoch;
    s.gradient_steps = 10 * epoch;
    s.samples = 1000;
    s.minibatches = 10;
    file.add_update(s, 1000.0, 0.1, training::RunTimes{}, training::EpisodeWindow{1, 5.0, 1000});
    std::vector<double> returns;
    for (std::size_t i = 0; i < episodes; ++i) {
      const double peak = (epoch == 40 && i == 0) ? 5000.0 : 0.0;
      returns.push_back(10.0 * static_cast<double>(epoch) + 100.0 * static_cast<double>(i) +
                        static_cast<double>(seed) + peak + 0.1);
    }
    file.add_evaluation(epoch, 1000 * epoch, 10 * epoch,
                        evaluation::summarize_episodes(returns, std::vector<int>(episodes, 1000)));
  }
}

}  // namespace

TEST(FirstTestEpisodes, KeepsTheFirstReturnsAndTheirMeanAndStd) {
  TempDir dir;
  write_run(dir.file("three.csv"), 3, "deterministic", 0);
  analysis::RunRecord run = analysis::read_progress_record(dir.file("three.csv"));
  EXPECT_EQ(run.identity.test_policy, "deterministic");
  EXPECT_EQ(run.identity.test_episodes, 3u);
  const ppos::Evaluation before = run.evaluations[9];
  analysis::keep_first_test_episodes(run, 2);
  const ppos::Evaluation& e = run.evaluations[9];
  EXPECT_EQ(e.episodes, 2u);
  ASSERT_EQ(e.returns.size(), 2u);
  EXPECT_EQ(e.returns[0], before.returns[0]);
  EXPECT_EQ(e.returns[1], before.returns[1]);
  EXPECT_DOUBLE_EQ(e.mean_return, (before.returns[0] + before.returns[1]) / 2.0);
  EXPECT_DOUBLE_EQ(e.std_return, 50.0);    // two returns 100 apart: population std 50
  EXPECT_TRUE(std::isnan(e.mean_length));  // the episodes' own lengths are not recorded
  // As many as were played: nothing changes, the mean length included.
  analysis::keep_first_test_episodes(run, 2);
  analysis::RunRecord again = analysis::read_progress_record(dir.file("three.csv"));
  analysis::keep_first_test_episodes(again, 3);
  EXPECT_EQ(again.evaluations[9].mean_return, before.mean_return);
  EXPECT_EQ(again.evaluations[9].mean_length, 1000.0);
}

TEST(FirstTestEpisodes, RefusesTooFewEpisodesStochasticOnesAndRunsOfUnknownPolicy) {
  TempDir dir;
  write_run(dir.file("det.csv"), 2, "deterministic", 0);
  write_run(dir.file("sto.csv"), 2, "stochastic", 0);
  analysis::RunRecord det = analysis::read_progress_record(dir.file("det.csv"));
  try {
    analysis::keep_first_test_episodes(det, 3);
    FAIL() << "3 of 2 episodes";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(dir.file("det.csv") + ": --test-episodes 3: evaluation 1 "
                                                               "has 2 test episodes"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(analysis::keep_first_test_episodes(det, 0), std::invalid_argument);
  analysis::RunRecord sto = analysis::read_progress_record(dir.file("sto.csv"));
  try {
    analysis::keep_first_test_episodes(sto, 1);
    FAIL() << "stochastic episodes cut";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("its test episodes are stochastic"), std::string::npos)
        << e.what();
  }
  analysis::keep_first_test_episodes(sto, 2);  // all of them: the run as it was
  analysis::RunRecord unknown = analysis::read_progress_record(dir.file("det.csv"));
  unknown.identity.test_policy.clear();  // as an old bag's
  try {
    analysis::keep_first_test_episodes(unknown, 1);
    FAIL() << "a run of unknown test policy cut";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("does not record which policy"), std::string::npos)
        << e.what();
  }
}

TEST(FirstTestEpisodes, AnalysedRunsOfThreeEpisodesScoreAsRunsOfOne) {
  // Two seeds of 3 episodes per evaluation, analysed with --test-episodes 1, give Table 1 and
  // the run scores of the same runs recorded with their first episode only; as recorded, their
  // scores are the mean of 3 (100 higher, the peak at epoch 40 a third as high).
  TempDir dir;
  std::vector<std::string> three, one;
  for (std::uint64_t seed : {0, 1}) {
    three.push_back(dir.file("three_s" + std::to_string(seed) + ".csv"));
    one.push_back(dir.file("one_s" + std::to_string(seed) + ".csv"));
    write_run(three.back(), 3, "deterministic", seed);
    write_run(one.back(), 1, "deterministic", seed);
  }
  const auto analyse = [&](const std::vector<std::string>& runs, const char* out,
                           std::vector<const char*> extra) {
    std::vector<const char*> args = {"ppos_analyze", "--no-figures", "--window", "5", "--out"};
    const std::string out_dir = dir.file(out);
    args.push_back(out_dir.c_str());
    for (const char* a : extra) args.push_back(a);
    for (const std::string& r : runs) args.push_back(r.c_str());
    const analysis::AnalysisOptions options =
        analysis::parse_command_line(static_cast<int>(args.size()), args.data());
    std::ostringstream text, err;
    EXPECT_EQ(analysis::run_analysis(options, text, err), 0) << err.str();
    return analysis::test_support::read_file(out_dir + "/table1.csv");
  };
  const std::string rescored = analyse(three, "rescored", {"--test-episodes", "1"});
  const std::string as_recorded = analyse(three, "as_recorded", {});
  const std::string recorded_one = analyse(one, "one", {});
  EXPECT_EQ(rescored, recorded_one);
  EXPECT_NE(rescored, as_recorded);
  // A task's own N wins over the others' N.
  EXPECT_EQ(analyse(three, "other_task", {"--test-episodes", "Reacher=2", "--test-episodes", "1"}),
            recorded_one);
  EXPECT_EQ(
      analyse(three, "own_task", {"--test-episodes", "1", "--test-episodes", "HalfCheetah=3"}),
      as_recorded);
}
