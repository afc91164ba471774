#include "ppos/analysis/analysis_options.hpp"

#include <cerrno>
#include <cstdlib>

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

std::string usage_text() {
  return "Usage: ppos_analyze [options] RUN...\n"
         "Reads ppos training runs, each a bag or a progress file (FILE.csv, the progress CSV\n"
         "of ppos_train and the trainer node: the run without its individual training\n"
         "episodes), any mix of tasks, methods, alpha values and seeds (each says what it is),\n"
         "prints the paper's Table 1 as Markdown and writes the statistics, the curves (CSV)\n"
         "and figures (PNG, with gnuplot) below the output directory.\n"
         "\n"
         "Options:\n"
         "  --out DIR        output directory (default ./ppos_analysis)\n"
         "  --window N       evaluations (epochs) averaged around each run's best one for\n"
         "                   Table 1 (default 50, the paper's)\n"
         "  --bins N         environment-step bins of the aggregated curves, per task\n"
         "                   (default 100)\n"
         "  --x AXIS         env_steps (default) or gradient_steps: the counter the aggregated\n"
         "                   curves and figures are drawn against\n"
         "  --no-figures     write the table and CSV files only\n"
         "  --gnuplot PATH   gnuplot executable (default: gnuplot from PATH)\n"
         "  -h, --help       this text\n"
         "\n"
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
         "recorded, with a warning naming the fields they lack (read as empty or 0).\n";
}

AnalysisOptions parse_command_line(int argc, const char* const* argv) {
  AnalysisOptions options;
  bool only_bags = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (only_bags || arg.empty() || arg[0] != '-' || arg == "-") {
      options.bags.push_back(arg);
      continue;
    }
    if (arg == "--") {
      only_bags = true;
      continue;
    }
    // --name=value or --name value
    std::string name = arg, value;
    bool has_value = false;
    if (const std::size_t equals = arg.find('=');
        arg.rfind("--", 0) == 0 && equals != std::string::npos) {
      name = arg.substr(0, equals);
      value = arg.substr(equals + 1);
      has_value = true;
    }
    const auto take_value = [&]() {
      if (has_value) return value;
      if (i + 1 >= argc) throw UsageError(name + " needs a value");
      return std::string(argv[++i]);
    };
    if (name == "-h" || name == "--help") {
      throw HelpRequested();
    } else if (name == "--out") {
      options.out_dir = take_value();
      if (options.out_dir.empty()) throw UsageError("--out needs a directory");
    } else if (name == "--window") {
      options.window = positive_integer(name, take_value());
    } else if (name == "--bins") {
      options.bins = positive_integer(name, take_value());
    } else if (name == "--x") {
      const std::string axis = take_value();
      try {
        options.x_axis = parse_axis(axis);
      } catch (const std::invalid_argument& e) {
        throw UsageError("--x " + axis + ": expected env_steps or gradient_steps");
      }
    } else if (name == "--gnuplot") {
      options.gnuplot = take_value();
      if (options.gnuplot.empty()) throw UsageError("--gnuplot needs a program");
    } else if (name == "--no-figures" && !has_value) {
      options.figures = false;
    } else {
      throw UsageError("unknown option '" + arg + "'");
    }
  }
  if (options.bags.empty()) throw UsageError("no bag given");
  return options;
}

}  // namespace ppos::analysis
