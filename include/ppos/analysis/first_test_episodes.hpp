#pragma once
/// @file
/// A run's evaluations scored as a run of fewer test episodes per evaluation would have scored
/// them. A deterministic evaluation re-seeds every test environment and gives each its own
/// stream, so its first K episodes are, bit for bit, those a K-episode evaluation plays
/// (TrainingRun.ADeterministicEvaluationsFirstEpisodesAreThoseOfAShorterOne): runs recorded with
/// more episodes than a preset now plays are scored exactly as that preset would score them.

#include <cstddef>

#include "ppos/analysis/run_record.hpp"

namespace ppos::analysis {

/// Keeps the first `episodes` test returns of every evaluation of `run`, and sets its episodes,
/// mean and (population) std return to theirs. An evaluation of exactly `episodes` is left as it
/// is, whatever played it. A cut evaluation's mean length becomes NaN: a progress file or bag
/// records one mean length per evaluation, not the episodes' lengths. Throws
/// std::invalid_argument naming run.source when `episodes` is 0, when an evaluation has fewer,
/// or when one must be cut and the run's test policy is not known to be deterministic
/// (stochastic episodes draw their action noise from one shared stream; a bag does not record
/// its test policy).
void keep_first_test_episodes(RunRecord& run, std::size_t episodes);

}  // namespace ppos::analysis
