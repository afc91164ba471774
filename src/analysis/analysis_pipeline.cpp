#include "ppos/analysis/analysis_pipeline.hpp"

#include <filesystem>
#include <ostream>
#include <utility>

#include "ppos/analysis/bag_reader.hpp"
#include "ppos/analysis/claims.hpp"
#include "ppos/analysis/curves.hpp"
#include "ppos/analysis/first_test_episodes.hpp"
#include "ppos/analysis/gnuplot_figures.hpp"
#include "ppos/analysis/method_comparison.hpp"
#include "ppos/analysis/output_files.hpp"
#include "ppos/analysis/paired_tests.hpp"
#include "ppos/analysis/progress_reader.hpp"
#include "ppos/analysis/run_grouping.hpp"
#include "ppos/analysis/table1.hpp"
#include "ppos/analysis/table1_readings.hpp"

namespace ppos::analysis {

namespace {
constexpr const char* kTool = "ppos_analyze";
}  // namespace

int run_analysis(const AnalysisOptions& options, std::ostream& out, std::ostream& err) {
  bool failed = false;
  std::vector<RunRecord> runs;
  for (const std::string& bag : options.bags) {
    try {
      RunRecord run = is_progress_file(bag) ? read_progress_record(bag) : read_run_record(bag);
      auto episodes = options.test_episodes.find(run.identity.task);
      if (episodes == options.test_episodes.end()) episodes = options.test_episodes.find("");
      if (episodes != options.test_episodes.end()) keep_first_test_episodes(run, episodes->second);
      runs.push_back(std::move(run));
      for (const std::string& warning : runs.back().warnings) {
        err << kTool << ": warning: " << bag << ": " << warning << "\n";
      }
    } catch (const std::exception& e) {
      // BagReadError names the bag already; anything else (bad_alloc, ...) gets it added.
      const std::string what = e.what();
      err << kTool << ": error: " << (what.rfind(bag, 0) == 0 ? what : bag + ": " + what) << "\n";
      failed = true;
    }
  }
  if (runs.empty()) {
    err << kTool << ": error: no bag could be analysed\n";
    return 1;
  }

  try {
    const std::vector<RunGroup> groups = group_runs(runs);
    for (const std::string& warning : grouping_warnings(groups)) {
      err << kTool << ": warning: " << warning << "\n";
    }
    const Table1 table = compute_table1(groups, options.window);
    const std::string sweep = alpha_sweep_markdown(table);
    const std::string markdown = table1_markdown(table) + (sweep.empty() ? "" : "\n" + sweep);
    out << markdown;

    const std::filesystem::path root(options.out_dir);
    const std::pair<const char*, std::string> tables[] = {
        {"table1.md", markdown},
        {"table1.csv", table1_csv(table)},
        {"run_scores.csv", run_scores_csv(table)},
        {"comparison.md", method_comparison_markdown(table)},
        {"comparison.csv", method_comparison_csv(table)},
        {"paired_tests.md", paired_tests_markdown(table)},
        {"paired_tests.csv", paired_tests_csv(table)},
        {"alpha_rule.md", alpha_rule_markdown(table)},
        {"alpha_rule.csv", alpha_rule_csv(table)},
        {"cell_bootstrap.csv", cell_bootstrap_csv(table)},
        {"readings.md", readings_markdown(table)},
        {"readings.csv", readings_csv(table)},
        {"claims.md", claims_markdown(table)},
        {"claims.csv", claims_csv(table)},
    };
    std::string names;
    for (const auto& [name, text] : tables) {
      write_text_file((root / name).string(), text);
      names += std::string(name) + ", ";
    }
    const CurveFiles curves = write_curves(groups, options.out_dir, options.bins, options.x_axis);
    out << "\nWrote " << options.out_dir << "/: " << names << curves.run_files.size()
        << " per-run CSV files (runs/), " << curves.aggregate_files.size()
        << " aggregated and per-seed curves (aggregate/)";

    if (options.figures) {
      const std::optional<std::string> terminal = detect_png_terminal(options.gnuplot);
      if (!terminal) {
        out << "\n";
        err << kTool << ": warning: " << options.gnuplot
            << " cannot be run or has no png terminal: no figures drawn\n";
        return failed ? 1 : 0;
      }
      GnuplotOptions gnuplot;
      gnuplot.executable = options.gnuplot;
      gnuplot.x_label = axis_label(options.x_axis);
      const std::vector<std::string> pngs =
          draw_figures(groups, table, options.out_dir, *terminal, gnuplot);
      out << ", " << pngs.size() << " figures (figures/, gnuplot " << *terminal << ")";
    }
    out << "\n";
  } catch (const std::exception& e) {
    out << "\n";
    err << kTool << ": error: " << e.what() << "\n";
    return 1;
  }
  return failed ? 1 : 0;
}

}  // namespace ppos::analysis
