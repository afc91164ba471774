#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "ppos/analysis/bag_reader.hpp"
#include "ppos/analysis/curves.hpp"
#include "test_support.hpp"

namespace ppos::analysis {
namespace {

using test_support::TempDir;

/// Rows of a CSV text without its header, split at commas.
std::vector<std::vector<std::string>> csv_rows(const std::string& text, std::string* header) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, *header);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream fields_in(line);
    std::string field;
    while (std::getline(fields_in, field, ',')) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

TEST(Resample, BinMeanInterpolationAndNoExtrapolation) {
  // Grid of 10 bins of 1000 steps over [0, 10000].
  const EnvStepGrid grid = EnvStepGrid::covering(10000.0, 10);
  ASSERT_DOUBLE_EQ(grid.width, 1000.0);
  const Series series = {{1000, 1}, {3000, 3}, {3100, 5}, {9000, 9}};
  const auto values = resample(series, grid);
  ASSERT_EQ(values.size(), 10u);
  EXPECT_FALSE(values[0]);            // centre 500 is before the first sample
  EXPECT_DOUBLE_EQ(*values[1], 1.0);  // holds the sample at 1000
  // Empty; centre 2500 between (1000, 1) and (3000, 3): 1 + 2 * 1500 / 2000 = 2.5.
  EXPECT_DOUBLE_EQ(*values[2], 2.5);
  EXPECT_DOUBLE_EQ(*values[3], 4.0);  // mean of 3 and 5
  // Empty; centre 4500 between (3100, 5) and (9000, 9): 5 + 4 * 1400 / 5900.
  EXPECT_NEAR(*values[4], 5.0 + 4.0 * 1400.0 / 5900.0, 1e-12);
  EXPECT_DOUBLE_EQ(*values[9], 9.0);  // the sample at 9000; nothing after it
  EXPECT_TRUE(resample({}, grid)[3] == std::nullopt);
}

TEST(Resample, LastBinIsClosedOnTheRight) {
  const EnvStepGrid grid = EnvStepGrid::covering(4000.0, 4);
  EXPECT_EQ(grid.bin_of(4000.0), 3u);
  EXPECT_EQ(grid.bin_of(3999.0), 3u);
  EXPECT_EQ(grid.bin_of(1000.0), 1u);
  EXPECT_EQ(grid.bin_of(0.0), 0u);
  EXPECT_THROW(EnvStepGrid::covering(1.0, 0), std::invalid_argument);
}

TEST(Aggregate, RunThatStopsEarlyLowersN) {
  const EnvStepGrid grid = EnvStepGrid::covering(4000.0, 4);  // centres 500 1500 2500 3500
  const std::vector<Series> runs = {{{500, 1}, {1500, 3}, {2500, 5}, {3500, 7}},
                                    {{500, 3}, {1500, 5}}};
  const std::vector<AggregatePoint> points = aggregate(runs, grid);
  ASSERT_EQ(points.size(), 4u);
  EXPECT_DOUBLE_EQ(points[0].env_steps, 500.0);
  EXPECT_EQ(points[0].summary.n, 2u);
  EXPECT_DOUBLE_EQ(points[0].summary.mean, 2.0);
  // Two seeds 1 and 3: half width t_{0.8,1} * sqrt(2) / sqrt(2) = tan(0.3 pi).
  EXPECT_NEAR(points[0].summary.high, 2.0 + std::tan(M_PI * 0.3), 1e-10);
  EXPECT_EQ(points[3].summary.n, 1u);
  EXPECT_DOUBLE_EQ(points[3].summary.mean, 7.0);
  EXPECT_TRUE(std::isnan(points[3].summary.low));
  EXPECT_NE(aggregate_csv(points).find("3500,7,nan,nan,nan,1\n"), std::string::npos);
}

TEST(Curves, CsvFromBagsEqualsHandComputation) {
  TempDir dir;
  std::vector<RunRecord> runs;
  for (const std::string& bag : test_support::write_hand_computed_bags(dir)) {
    runs.push_back(read_run_record(bag));
  }
  const std::vector<RunGroup> groups = group_runs(runs);
  const std::string out = dir.file("out");
  const CurveFiles files = write_curves(groups, out, 6);
  // 5 bags x 3 raw files; 3 groups x 5 metrics x (mean and band, every seed).
  EXPECT_EQ(files.run_files.size(), 15u);
  EXPECT_EQ(files.aggregate_files.size(), 30u);

  EXPECT_EQ(test_support::read_file(out + "/runs/HalfCheetah_ppo_seed1_evaluations.csv"),
            "epoch,env_steps,mean_return,std_return,mean_length,episodes\n"
            "1,2500,1,1,1000,4\n2,5000,2,1,1000,4\n3,7500,9,1,1000,4\n"
            "4,10000,4,1,1000,4\n5,12500,5,1,1000,4\n6,15000,6,1,1000,4\n");

  // HalfCheetah's grid: 6 bins over [0, 15000] (its last episode, update and evaluation are at
  // 15000), width 2500, centres 1250, 3750, ... 13750. PPO evaluations of epoch e at 2500 e:
  //   bin 0 (centre 1250) is before every evaluation: no row
  //   bin 1: epoch 1 -> seeds 1 and 0; bin 2: epoch 2 -> 2 and 1; bin 3: epoch 3 -> 9 and 2;
  //   bin 4: epoch 4 -> 4 and 3; bin 5 holds epochs 5 and 6 (15000 is in the closed last bin):
  //   seed 1 (5+6)/2 = 5.5, seed 2 (5+13)/2 = 9.
  // Two seeds a, b: mean (a+b)/2, sample std |a-b|/sqrt(2), 60% band
  // mean -/+ t_{0.8,1} * std / sqrt(2) = mean -/+ tan(0.3 pi) |a-b| / 2.
  std::string header;
  const auto rows = csv_rows(
      test_support::read_file(out + "/aggregate/HalfCheetah_ppo_evaluation_return.csv"), &header);
  EXPECT_EQ(header, "env_steps,mean,std,ci60_low,ci60_high,runs");
  const double t = std::tan(M_PI * 0.3);
  const double centres[] = {3750, 6250, 8750, 11250, 13750};
  const double seed1[] = {1, 2, 9, 4, 5.5};
  const double seed2[] = {0, 1, 2, 3, 9};
  ASSERT_EQ(rows.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const double m = (seed1[i] + seed2[i]) / 2, d = std::fabs(seed1[i] - seed2[i]);
    ASSERT_EQ(rows[i].size(), 6u);
    EXPECT_DOUBLE_EQ(std::stod(rows[i][0]), centres[i]);
    EXPECT_NEAR(std::stod(rows[i][1]), m, 1e-9);
    EXPECT_NEAR(std::stod(rows[i][2]), d / std::sqrt(2.0), 1e-9);
    EXPECT_NEAR(std::stod(rows[i][3]), m - t * d / 2, 1e-9);
    EXPECT_NEAR(std::stod(rows[i][4]), m + t * d / 2, 1e-9);
    EXPECT_EQ(rows[i][5], "2");
  }

  // Every seed's curve on the same grid, for the thin lines of the figures.
  const auto seeds = csv_rows(
      test_support::read_file(out + "/aggregate/HalfCheetah_ppo_evaluation_return_seeds.csv"),
      &header);
  EXPECT_EQ(header, "env_steps,seed1,seed2");
  ASSERT_EQ(seeds.size(), 5u);
  EXPECT_EQ(seeds[0], (std::vector<std::string>{"3750", "1", "0"}));
  EXPECT_EQ(seeds[4], (std::vector<std::string>{"13750", "5.5", "9"}));

  // Training returns per update: epoch e has episodes at 2500 (e-1) + 1250 (return 100 e) and
  // 2500 e (return 100 e + 1), both before update e at 2500 e: its training return is
  // 100 e + 0.5. Bin 0 is before update 1: no row; bin 1 holds update 1: 100.5; the closed last
  // bin updates 5 and 6: 550.5. Both seeds are alike: std 0 and a zero-width band.
  const auto training = csv_rows(
      test_support::read_file(out + "/aggregate/HalfCheetah_ppo_training_return.csv"), &header);
  ASSERT_EQ(training.size(), 5u);
  EXPECT_EQ(training[0], (std::vector<std::string>{"3750", "100.5", "0", "100.5", "100.5", "2"}));
  EXPECT_EQ(training[4][1], "550.5");
  const std::string updates =
      test_support::read_file(out + "/runs/HalfCheetah_ppo_seed1_updates.csv");
  EXPECT_NE(updates.find(",train_episodes,train_return\n1,2500,"), std::string::npos) << updates;
  EXPECT_NE(updates.find(",2,100.5\n"), std::string::npos) << updates;

  // Entropy of update e (at 2500 e) is 2 - 0.01 e: bin 1 -> 1.99; bin 5 -> (1.95 + 1.94) / 2.
  const auto entropy = csv_rows(
      test_support::read_file(out + "/aggregate/HalfCheetah_ppos_alpha0.3_entropy.csv"), &header);
  ASSERT_EQ(entropy.size(), 5u);
  EXPECT_NEAR(std::stod(entropy[0][1]), 1.99, 1e-12);
  EXPECT_NEAR(std::stod(entropy[4][1]), 1.945, 1e-12);

  // Clip fraction 0.01 e and max |r-1| 0.1 + 0.01 e of update e; bin 3 holds update 3.
  const auto clip = csv_rows(
      test_support::read_file(out + "/aggregate/HalfCheetah_ppo_clip_fraction.csv"), &header);
  EXPECT_NEAR(std::stod(clip[2][1]), 0.03, 1e-12);
  const auto deviation = csv_rows(
      test_support::read_file(out + "/aggregate/HalfCheetah_ppo_max_ratio_deviation.csv"), &header);
  EXPECT_NEAR(std::stod(deviation[2][1]), 0.13, 1e-12);
}

TEST(Curves, SeedsCsvLeavesARunsEmptyBinsAsNan) {
  // Grid of 4 bins over [0, 400]: run a has samples in bins 0 and 3 (and 1, 2 between them by
  // interpolation: 1 + 3 (150 - 10) / 380 and 1 + 3 (250 - 10) / 380), run b only in bin 1.
  const EnvStepGrid grid = EnvStepGrid::covering(400, 4);
  const std::vector<Series> runs = {{{10, 1.0}, {390, 4.0}}, {{150, 7.0}}};
  EXPECT_EQ(seeds_csv(runs, {"seed0", "seed1"}, grid),
            "env_steps,seed0,seed1\n50,1,nan\n150,2.10526315789,7\n250,2.89473684211,nan\n"
            "350,4,nan\n");
  EXPECT_THROW(seeds_csv(runs, {"seed0"}, grid), std::invalid_argument);
}

TEST(Curves, SameRunTwiceGetsDistinctFiles) {
  TempDir dir;
  RunRecord run;
  run.source = "a.bag";
  run.identity.task = "Ant";
  run.identity.method = "ppo";
  run.evaluations.push_back(test_support::evaluation(1, 100, 1.0));
  std::vector<RunRecord> runs = {run, run};
  runs[1].source = "b.bag";
  write_curves(group_runs(runs), dir.path(), 10);
  EXPECT_TRUE(std::filesystem::exists(dir.file("runs/Ant_ppo_seed0_evaluations.csv")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("runs/Ant_ppo_seed0_2_evaluations.csv")));
}

TEST(Curves, EitherCounterIsTheXAxis) {
  RunRecord run;
  for (int k = 1; k <= 3; ++k) {
    ppos::Evaluation e;
    e.epoch = k;
    e.env_steps = 1000u * k;
    e.gradient_steps = 10u * k * k;  // not proportional: the two axes are told apart
    e.mean_return = k;
    run.evaluations.push_back(e);
  }
  const Series by_env = extract_series(run, CurveMetric::kEvaluationReturn);
  const Series by_grad = extract_series(run, CurveMetric::kEvaluationReturn, XAxis::kGradientSteps);
  ASSERT_EQ(by_env.size(), 3u);
  ASSERT_EQ(by_grad.size(), 3u);
  EXPECT_EQ(by_env[2].env_steps, 3000.0);
  EXPECT_EQ(by_grad[1].env_steps, 40.0);
  EXPECT_EQ(by_grad[2].value, 3.0);
  EXPECT_EQ(grid_for_runs({&run}, 10, XAxis::kGradientSteps).width, 9.0);
  std::string header;
  csv_rows(aggregate_csv(aggregate({by_grad}, EnvStepGrid::covering(90, 3)), XAxis::kGradientSteps),
           &header);
  EXPECT_EQ(header, "gradient_steps,mean,std,ci60_low,ci60_high,runs");
  EXPECT_EQ(parse_axis(axis_name(XAxis::kGradientSteps)), XAxis::kGradientSteps);
  EXPECT_THROW(parse_axis("steps"), std::invalid_argument);
}

}  // namespace
}  // namespace ppos::analysis
