#pragma once
/// @file
/// Command line of ppos_analyze.

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/analysis/curves.hpp"
#include "ppos/analysis/table1.hpp"

namespace ppos::analysis {

/// What to analyse and where to put the results.
struct AnalysisOptions {
  std::vector<std::string> bags;
  std::string out_dir = "ppos_analysis";  ///< CSV files, scripts and figures go below it
  std::size_t window = kDefaultWindow;    ///< evaluations averaged around the best (Table 1)
  std::size_t bins = kDefaultBins;        ///< grid bins per task for the aggregated curves
  XAxis x_axis = XAxis::kEnvSteps;        ///< what the curves are drawn against (--x)
  /// Per task, the test episodes each evaluation is scored by: its first N, as a run of N per
  /// evaluation would have been scored (keep_first_test_episodes()). Key "": every task not
  /// named. A task in neither: as recorded.
  std::map<std::string, std::size_t> test_episodes;
  bool figures = true;              ///< draw PNGs with gnuplot
  std::string gnuplot = "gnuplot";  ///< gnuplot executable
};

/// A command line that cannot be used; what() says why.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown by parse_command_line() for --help.
class HelpRequested : public std::exception {
 public:
  const char* what() const noexcept override { return "help requested"; }
};

/// Parses `ppos_analyze [options] BAG...`. Throws UsageError or HelpRequested.
AnalysisOptions parse_command_line(int argc, const char* const* argv);

/// The --help text.
std::string usage_text();

}  // namespace ppos::analysis
