#pragma once
/// @file
/// Reading a run's progress file (training::ProgressFile, `ppos progress 1`) into a RunRecord:
/// its identity lines become the RunInfo, its rows the evaluations, the updates and their
/// training returns (train_episodes, train_return, train_length). It holds no individual
/// training episodes (an update row summarises those that ended since the previous update), so
/// RunRecord::episodes is empty for such a run; Table 1, the curves and every per-update series
/// are the bag's, number for number (the returns are written exactly).

#include <string>

#include "ppos/analysis/run_record.hpp"

namespace ppos::analysis {

/// True when `path` names a progress file (".csv"): what ppos_analyze reads with
/// read_progress_record() instead of as a bag.
bool is_progress_file(const std::string& path);

/// Reads the progress file at `path`. Throws BagReadError (naming the file, the line and what
/// is wrong) for a file that is not a ppos progress file, a row that does not parse or has the
/// wrong number of columns, counts beyond any run's (a hostile file), or no evaluation. A last
/// line without its newline (a run killed while writing it) is left out with a warning.
RunRecord read_progress_record(const std::string& path);

}  // namespace ppos::analysis
