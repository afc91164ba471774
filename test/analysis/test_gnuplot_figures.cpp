#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "ppos/analysis/analysis_pipeline.hpp"
#include "ppos/analysis/gnuplot_figures.hpp"
#include "ppos/analysis/run_grouping.hpp"
#include "test_support.hpp"

namespace ppos::analysis {
namespace {

using test_support::RunSpec;
using test_support::TempDir;

bool is_png(const std::string& path) {
  const std::string bytes = test_support::read_file(path);
  return bytes.size() > 8 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

/// Noisy rising curves: three methods, three seeds on HalfCheetah, and a PPOS alpha sweep on
/// Ant, 40 epochs each.
std::vector<std::string> write_figure_bags(const TempDir& dir) {
  std::vector<std::string> bags;
  const auto add = [&](RunSpec spec, double ceiling) {
    spec.eval_returns.clear();
    for (int e = 1; e <= 40; ++e) {
      const double noise = 60.0 * std::sin(1.7 * e + 3.1 * static_cast<double>(spec.seed));
      const double seed_spread = 1.0 + 0.04 * (static_cast<double>(spec.seed) - 2.0);
      spec.eval_returns.push_back(ceiling * seed_spread * (1.0 - std::exp(-e / 10.0)) + noise);
    }
    bags.push_back(dir.file(spec.task + "_" + spec.method + "_" + std::to_string(spec.alpha) + "_" +
                            std::to_string(spec.seed) + ".bag"));
    test_support::write_training_bag(bags.back(), spec);
  };
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    RunSpec spec;
    spec.seed = seed;
    spec.method = "ppo";
    add(spec, 2000);
    spec.method = "pporb";
    add(spec, 2200);
    spec.method = "ppos";
    add(spec, 2500);
    RunSpec ant = spec;
    ant.task = "Ant";
    ant.obs_dim = 111;
    ant.act_dim = 8;
    for (double alpha : {0.1, 0.2, 0.3}) {
      ant.alpha = alpha;
      add(ant, alpha == 0.2 ? 3000 : 2400);
    }
  }
  return bags;
}

TEST(GnuplotFigures, PaperRegression) {
  // Spec: |O| = 376 gives 0.055, 111 gives 0.196, 17 gives 0.307.
  EXPECT_NEAR(paper_alpha_regression(376), 0.0547, 1e-3);
  EXPECT_NEAR(paper_alpha_regression(111), 0.1958, 1e-3);
  EXPECT_NEAR(paper_alpha_regression(17), 0.3073, 1e-3);
}

TEST(GnuplotFigures, EverySeedIsAThinLineUnderTheMeanAndItsBand) {
  std::vector<RunRecord> runs;
  for (const char* method : {"ppo", "ppos"}) {
    for (std::uint64_t seed = 0; seed < 3; ++seed) {
      RunRecord run;
      run.source = std::string(method) + std::to_string(seed);
      run.identity = test_support::identity("Ant", method, 0.2, seed);
      run.evaluations.push_back(test_support::evaluation(1, 1000, 1.0 + seed));
      ppos::UpdateStats u;
      u.update = 1;
      u.env_steps = 1000;
      u.entropy = 1.0;
      run.updates.push_back(u);
      runs.push_back(run);
    }
  }
  const std::vector<RunGroup> groups = group_runs(runs);
  const Table1 table = compute_table1(groups, 50);
  for (const Figure& figure : figure_scripts(groups, table, "png", GnuplotOptions{})) {
    if (figure.name != "Ant_entropy") continue;
    const std::string& gp = figure.script;
    const std::string ppo_seeds =
        "for [c=2:4] 'aggregate/Ant_ppo_entropy_seeds.csv' skip 1 using 1:c with lines lw 0.7 "
        "lc rgb '#801f77b4' notitle";
    const std::string ppo_band = "'aggregate/Ant_ppo_entropy.csv' skip 1 using 1:4:5";
    const std::string ppos_seeds = "for [c=2:4] 'aggregate/Ant_ppos_alpha0.2_entropy_seeds.csv'";
    ASSERT_NE(gp.find(ppo_seeds), std::string::npos) << gp;
    ASSERT_NE(gp.find(ppos_seeds), std::string::npos) << gp;
    // The seeds of every method are drawn before any band, so that no band hides a mean.
    EXPECT_LT(gp.find(ppos_seeds), gp.find(ppo_band)) << gp;
    EXPECT_NE(gp.find("thin: each seed"), std::string::npos) << gp;
    return;
  }
  ADD_FAILURE() << "no Ant_entropy figure";
}

// The sweep's scores per alpha: one line per seed through its alphas, the means with their
// bootstrap intervals, the paper's rule at Ant's |O| and PPO's mean.
TEST(GnuplotFigures, TheAlphaScoresShowEverySeedTheMeansTheRuleAndPpo) {
  std::vector<RunRecord> runs;
  const auto add = [&](const std::string& method, double alpha, std::uint64_t seed, double score) {
    RunRecord run;
    run.source = method + std::to_string(alpha) + "_" + std::to_string(seed);
    run.identity = test_support::identity("Ant", method, alpha, seed);
    run.evaluations.push_back(test_support::evaluation(1, 1000, score));
    runs.push_back(run);
  };
  for (std::uint64_t seed = 0; seed < 2; ++seed) {
    add("ppos", 0.1, seed, 10.0 + static_cast<double>(seed));
    add("ppos", 0.3, seed, 30.0 + static_cast<double>(seed));
    add("ppo", 0.2, seed, 5.0);
  }
  const std::vector<RunGroup> groups = group_runs(runs);
  const Table1 table = compute_table1(groups, 50);
  for (const Figure& figure : figure_scripts(groups, table, "png", GnuplotOptions{})) {
    if (figure.name != "Ant_ppos_alpha_scores") continue;
    const std::string& gp = figure.script;
    // Seed 0 through alpha 0.1 and 0.3, a blank line, then seed 1.
    EXPECT_NE(gp.find("$seeds << EOD\n0.1,10\n0.3,30\n\n0.1,11\n0.3,31\n\nEOD\n"),
              std::string::npos)
        << gp;
    EXPECT_NE(gp.find("$means << EOD\n0.1,10.5,10,11\n0.3,30.5,30,31\nEOD\n"), std::string::npos)
        << gp;
    EXPECT_NE(gp.find("set arrow from 0.195633"), std::string::npos) << gp;
    EXPECT_NE(gp.find("5 with lines dt 3"), std::string::npos) << gp;  // PPO's mean
    return;
  }
  ADD_FAILURE() << "no Ant_ppos_alpha_scores figure";
}

TEST(GnuplotFigures, PngsAreDrawn) {
  if (!detect_png_terminal("gnuplot")) GTEST_SKIP() << "gnuplot with a png terminal not found";
  TempDir dir;
  AnalysisOptions options;
  options.bags = write_figure_bags(dir);
  options.out_dir = dir.file("analysis");
  std::ostringstream out, err;
  ASSERT_EQ(run_analysis(options, out, err), 0) << err.str();
  EXPECT_EQ(err.str(), "");
  for (const char* name :
       {"HalfCheetah_evaluation_return", "HalfCheetah_training_return", "HalfCheetah_entropy",
        "HalfCheetah_clip_fraction", "HalfCheetah_max_ratio_deviation", "Ant_evaluation_return",
        "Ant_ppos_alpha_sweep", "Ant_ppos_alpha_scores", "alpha_vs_obs_dim"}) {
    const std::string png = options.out_dir + "/figures/" + name + ".png";
    EXPECT_TRUE(is_png(png)) << png;
    EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/figures/" + name + ".gp")) << name;
  }
  // Keep a copy for a human to look at when asked to.
  if (const char* keep = std::getenv("PPOS_ANALYSIS_KEEP_FIGURES")) {
    std::filesystem::copy(options.out_dir, keep,
                          std::filesystem::copy_options::recursive |
                              std::filesystem::copy_options::overwrite_existing);
  }
}

TEST(GnuplotFigures, FailingGnuplotIsAnErrorNamingTheScript) {
  TempDir dir;
  // `false` runs, exits 1 and so is not a usable gnuplot: no terminal is detected.
  EXPECT_FALSE(detect_png_terminal("false").has_value());
  EXPECT_FALSE(detect_png_terminal("/nonexistent/gnuplot").has_value());
  test_support::write_text_file_for_test(dir.file("figures/broken.gp"), "plot nonsense(\n");
  if (!detect_png_terminal("gnuplot")) GTEST_SKIP() << "gnuplot not found";
  try {
    run_gnuplot("gnuplot", dir.path(), "figures/broken.gp");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("figures/broken.gp"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ppos::analysis
