#include "ppos/analysis/analysis_options.hpp"

#include <cerrno>
#include <cstdlib>

#include "ppos/cli/command_line.hpp"

namespace ppos::analysis {

namespace {

/// A positive integer option value.
std::size_t positive_integer(const std::string& option, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || text[0] == '-' || *end != '\0' || errno != 0 || value == 0) {
    throw UsageError(option + " needs a positive integer, got '" + text + "'");
  }
  return static_cast<std::size_t>(value);
}

}  // namespace

namespace {

/// ppos_analyze's command line on CLI11: the runs (positional) and the options, as text.
struct AnalyzeFlags {
  CLI::App app;
  std::vector<std::string> runs;
  std::string out, window, bins, x, gnuplot;
  std::vector<std::string> test_episodes;
  bool no_figures = false;
  CLI::Option *out_option, *window_option, *bins_option, *x_option, *gnuplot_option,
      *test_episodes_option;

  AnalyzeFlags() {
    app.description(
        "Reads ppos training runs, each a bag or a progress file (FILE.csv, the progress CSV\n"
        "of ppos_train and the trainer node: the run without its individual training\n"
        "episodes), any mix of tasks, methods, alpha values and seeds (each says what it is),\n"
        "prints the paper's Table 1 as Markdown and writes the statistics, the curves (CSV)\n"
        "and figures (PNG, with gnuplot) below the output directory. A RUN after -- may\n"
        "begin with '-'.");
    app.add_option("RUN", runs, "a bag or a progress file");
    out_option = app.add_option("--out", out, "output directory (default ./ppos_analysis)")
                     ->type_name("DIR");
    window_option = app.add_option("--window", window,
                                   "evaluations (epochs) averaged around each run's best one for "
                                   "Table 1 (default 50, the paper's)")
                        ->type_name("N");
    test_episodes_option =
        app.add_option("--test-episodes", test_episodes,
                       "score every evaluation by its first N test episodes, as a run of N "
                       "per evaluation would have scored it (deterministic test episodes only; "
                       "bags recorded before 2026-12-25 do not say which; default: all); "
                       "TASK=N: that task's runs only (repeatable; N alone: the other tasks)")
            ->type_name("[TASK=]N");
    bins_option = app.add_option("--bins", bins,
                                 "environment-step bins of the aggregated curves, per task "
                                 "(default 100)")
                      ->type_name("N");
    x_option = app.add_option("--x", x,
                              "env_steps (default) or gradient_steps: the counter the aggregated "
                              "curves and figures are drawn against")
                   ->type_name("AXIS");
    app.add_flag("--no-figures", no_figures, "write the table and CSV files only")
        ->disable_flag_override();
    gnuplot_option =
        app.add_option("--gnuplot", gnuplot, "gnuplot executable (default: gnuplot from PATH)")
            ->type_name("PATH");
    for (CLI::Option* opt : app.get_options()) {
      opt->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    }
    app.get_option("RUN")->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    // One value per occurrence (a run after it stays a run), every occurrence kept.
    test_episodes_option->allow_extra_args(false)->multi_option_policy(
        CLI::MultiOptionPolicy::TakeAll);
    app.footer(
        "Files below the output directory:\n"
        "  table1.md, table1.csv     Table 1 (per run: the mean test return over the --window\n"
        "                            evaluations around its best; mean ± sample std over seeds)\n"
        "  run_scores.csv            every run's score and window\n"
        "  comparison.md/.csv        each cell's mean with its 95% t interval beside the\n"
        "                            paper's; PPOS against PPO and PPORB, unpaired (Welch)\n"
        "  paired_tests.md/.csv      PPOS against PPO and PPORB paired by seed: mean\n"
        "                            difference, 95% interval, t, dof, p, Holm-adjusted p over\n"
        "                            the table, Hedges' g_z with its noncentral-t interval;\n"
        "                            paired_tests.md and cell_bootstrap.csv also every cell's\n"
        "                            mean with its 95% percentile-bootstrap interval\n"
        "  readings.md/.csv          the Table 1 statistic in each reading of the paper's\n"
        "                            sentence: test or training returns, evaluations or updates\n"
        "                            as iterations, std with n - 1 or n; beside the paper's\n"
        "  claims.md/.csv            max |r-1| and clip fraction (all updates, last 10%),\n"
        "                            entropy (final, mean) per cell with bootstrap intervals\n"
        "  runs/, aggregate/         per-run series; per group the mean curve with its 60%\n"
        "                            band and every seed's curve (CSV)\n"
        "  figures/                  the PNGs and their gnuplot scripts\n"
        "\n"
        "Exit status: 0 when every bag was analysed and every output written, 1 when a bag\n"
        "could not be analysed (the others still are) or an output failed, 2 on a usage\n"
        "error. Truncated or unindexed bags are recovered up to their last whole message,\n"
        "with a warning. Bags of older message definitions are read by the definition they\n"
        "recorded, with a warning naming the fields they lack (read as empty or 0).");
    cli::set_up_help(app, "ppos_analyze [options] RUN...", 19, 88);
  }
};

}  // namespace

std::string usage_text() {
  return AnalyzeFlags().app.help();
}

AnalysisOptions parse_command_line(int argc, const char* const* argv) {
  AnalyzeFlags flags;
  try {
    if (!cli::parse(flags.app, argc, argv).empty()) throw HelpRequested();
  } catch (const cli::UsageError& e) {
    throw UsageError(e.what());
  }
  AnalysisOptions options;
  options.bags = flags.runs;
  if (flags.out_option->count() > 0) {
    options.out_dir = flags.out;
    if (options.out_dir.empty()) throw UsageError("--out needs a directory");
  }
  if (flags.window_option->count() > 0) options.window = positive_integer("--window", flags.window);
  for (const std::string& given : flags.test_episodes) {
    const auto eq = given.find('=');
    const std::string task = eq == std::string::npos ? "" : given.substr(0, eq);
    if (eq == 0) throw UsageError("--test-episodes " + given + ": no task before '='");
    if (options.test_episodes.count(task) > 0) {
      throw UsageError("--test-episodes " + given + ": " +
                       (task.empty() ? std::string("N") : task) + " given twice");
    }
    options.test_episodes[task] =
        positive_integer("--test-episodes", eq == std::string::npos ? given : given.substr(eq + 1));
  }
  if (flags.bins_option->count() > 0) options.bins = positive_integer("--bins", flags.bins);
  if (flags.x_option->count() > 0) {
    try {
      options.x_axis = parse_axis(flags.x);
    } catch (const std::invalid_argument& e) {
      throw UsageError("--x " + flags.x + ": expected env_steps or gradient_steps");
    }
  }
  if (flags.gnuplot_option->count() > 0) {
    options.gnuplot = flags.gnuplot;
    if (options.gnuplot.empty()) throw UsageError("--gnuplot needs a program");
  }
  options.figures = !flags.no_figures;
  if (options.bags.empty()) throw UsageError("no bag given");
  return options;
}

}  // namespace ppos::analysis
