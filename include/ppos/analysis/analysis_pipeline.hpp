#pragma once
/// @file
/// The whole analysis, as ppos_analyze runs it: read every bag, print Table 1, write the
/// curves as CSV, draw the figures.

#include <iosfwd>

#include "ppos/analysis/analysis_options.hpp"

namespace ppos::analysis {

/// Runs the analysis. Table 1 (Markdown) and a summary of the files written go to `out`;
/// warnings and errors, each naming its bag, go to `err`. A bag that cannot be analysed is
/// reported and left out; the others are still analysed. Returns the exit status: 0 when
/// every bag was analysed and every output written, 1 otherwise.
int run_analysis(const AnalysisOptions& options, std::ostream& out, std::ostream& err);

}  // namespace ppos::analysis
