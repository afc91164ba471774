#pragma once
/// @file
/// The paper's figures drawn by gnuplot from the aggregated CSV files: for each task the
/// evaluation return (Fig. 3), training episode return, policy entropy (Fig. 4), clip fraction
/// and max |r - 1| over environment steps, one line per method with its shaded 60% band over a
/// thin line per seed; for
/// a method run with several alpha values the reward curves per alpha (Fig. 5) and the Table 1
/// statistic against alpha (every seed, the means, the paper's rule); and the best alpha
/// against the observation dimension with the paper's regression (Fig. 6).
///
/// gnuplot runs as a subprocess on a generated script, in the output directory; the scripts
/// are kept next to the PNGs (`figures/<name>.gp`, paths relative to the output directory) so
/// that a figure can be restyled and redrawn by hand: `cd OUT && gnuplot figures/<name>.gp`.

#include <optional>
#include <string>
#include <vector>

#include "ppos/analysis/run_grouping.hpp"
#include "ppos/analysis/table1.hpp"

namespace ppos::analysis {

/// How to run gnuplot.
struct GnuplotOptions {
  std::string executable = "gnuplot";  ///< name looked up in PATH, or a path
  int width = 900;                     ///< pixels
  int height = 600;                    ///< pixels
  std::string x_label =
      "environment steps";  ///< of the curves (the counter they are drawn against)
};

/// The PNG terminal this gnuplot supports: "pngcairo" (antialiased) if it has it, else "png";
/// empty when gnuplot cannot be run or has neither.
std::optional<std::string> detect_png_terminal(const std::string& executable);

/// Runs `executable` on `script` (a path relative to `working_dir`) in `working_dir`, without
/// a shell. Throws std::runtime_error naming the script, with gnuplot's error output, when it
/// cannot be started or fails.
void run_gnuplot(const std::string& executable, const std::string& working_dir,
                 const std::string& script);

/// The paper's alpha regression, alpha(|O|) = 0.3333 exp(-0.0048 |O|) (spec, misprint 2).
double paper_alpha_regression(double obs_dim);

/// One figure: its name and script. The script draws `figures/<name>.png` from the CSV files
/// of write_curves(), all paths relative to the output directory.
struct Figure {
  std::string name;    ///< e.g. "HalfCheetah_evaluation_return"
  std::string script;  ///< gnuplot script text
};

/// The scripts of every figure for `groups` (write_curves() must have written their CSV
/// files). `table` chooses the alpha shown per method when several were run and gives the
/// best alpha per (task, method) for Fig. 6. `terminal` is "pngcairo" or "png".
std::vector<Figure> figure_scripts(const std::vector<RunGroup>& groups, const Table1& table,
                                   const std::string& terminal, const GnuplotOptions& options);

/// Writes each figure's script below
/// `out_dir/figures` and runs gnuplot on it. Returns the PNG paths written. Throws
/// std::runtime_error naming the script when gnuplot fails.
std::vector<std::string> draw_figures(const std::vector<RunGroup>& groups, const Table1& table,
                                      const std::string& out_dir, const std::string& terminal,
                                      const GnuplotOptions& options);

}  // namespace ppos::analysis
