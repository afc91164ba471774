#pragma once
/// @file
/// The progress file of a run: a CSV that grows by one row per update and per evaluation while
/// the run goes on, for plotting it live (as Stable-Baselines3's progress.csv or Tianshou's
/// logger) and as the compact record of a finished run that ppos_analyze reads like a bag.
///
/// Layout (`ppos progress 1`):
///
///     # ppos progress 1
///     # task: HalfCheetah            the run's identity, one `# key: value` line each (RunInfo's
///     # method: ppos                 fields), then `# config.<field>: value` for every field
///     ...                            of the learner's configuration
///     kind,update,epoch,env_steps,...   the header, then one row per update or evaluation
///     update,1,,2048,...
///     evaluation,,1,2500,...
///
/// Rows are whole lines written with one write(2) each (O_APPEND), so a run killed with SIGKILL
/// leaves a file whose every line is complete. A resumed run keeps the rows up to its
/// checkpoint (later ones are trained again) and appends after them.

#include <cstdio>
#include <string>
#include <vector>

#include "ppos/core/online_trainer.hpp"
#include "ppos/evaluation/policy_evaluator.hpp"
#include "ppos/training/progress_format.hpp"

namespace ppos::training {

struct RunTimes;

/// The columns of a progress file, in order.
const std::vector<std::string>& progress_columns();

/// Training episodes that ended between two updates, as an update's row summarises them.
struct EpisodeWindow {
  long count = 0;
  double return_sum = 0.0;
  double length_sum = 0.0;
};

/// Appends the rows of one run.
class ProgressFile {
 public:
  /// Opens `path` for the run whose identity lines are `identity` (`key: value` each, without
  /// the leading "# "). With keep_updates > 0 or keep_epochs > 0 (a resumed run) an existing
  /// file of the same identity keeps its update rows up to keep_updates and its evaluation rows
  /// up to keep_epochs; otherwise (a new run, or a file of another run) it is started afresh.
  /// Throws std::runtime_error naming the file when it cannot be written.
  ProgressFile(const std::string& path, const std::vector<std::string>& identity, long keep_updates,
               long keep_epochs);
  ~ProgressFile();
  ProgressFile(const ProgressFile&) = delete;
  ProgressFile& operator=(const ProgressFile&) = delete;

  const std::string& path() const { return path_; }

  /// The row of an update (with the StepOutcome's rates, the run's times so far and the training
  /// episodes that ended since the previous update).
  void add_update(const core::UpdateStats& s, double steps_per_second, double update_seconds,
                  const RunTimes& times, const EpisodeWindow& episodes);
  /// The row of an evaluation.
  void add_evaluation(long epoch, long env_steps, long gradient_steps,
                      const evaluation::EvaluationResult& r);

 private:
  void append(const std::string& line);

  std::string path_;
  int fd_ = -1;
};

}  // namespace ppos::training
