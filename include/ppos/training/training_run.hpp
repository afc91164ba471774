#pragma once
/// @file
/// One training run, whoever brings its steps: training::StreamDriver drives it for the trainer
/// node (from simulator nodes over ROS) and ppos_train (from an in-process EnvPool). It owns the
/// OnlineTrainer, the evaluation schedule and evaluator, the checkpoint schedule, the episode
/// bookkeeping of the progress log, the budget and the time breakdown; it knows no ROS
/// (Eigen, MuJoCo and the standard library):
///
///     TrainingRun run(settings, agent, log);
///     for (view = first observations; ; view = next step) {
///       const core::StepOutcome& out = run.step(0, view);  // out's episodes, update
///       if (out.evaluation_due) run.start_evaluation(out.epoch);
///       while (auto e = run.take_evaluation()) publish(*e);  // the ones that ended
///       if (out.finished) { run.finish(); break; }          // final checkpoint
///       send(*out.actions);
///     }

#include <array>
#include <chrono>
#include <cstddef>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ppos/core/online_trainer.hpp"
#include "ppos/evaluation/policy_evaluator.hpp"
#include "ppos/training/log_sink.hpp"
#include "ppos/training/progress_file.hpp"

namespace ppos::training {

/// The budget's unit of `config` as RunInfo and the progress log name it: "env_steps" or
/// "gradient_steps".
std::string budget_unit_name(const core::PpoConfig& config);

/// Test episodes per evaluation when none are asked for: one. A score's noise from its one
/// initial state is then 4-20% of the spread over seeds on HalfCheetah, Ant and Humanoid (more
/// on Swimmer and Reacher, whose config/Reacher.yaml plays two: docs/RESULTS.md, "Evaluation
/// noise"), and in line the evaluations of a recommended
/// HalfCheetah run are a sixth of its time rather than 28% with two (docs/benchmarks.md). The
/// first episode of a deterministic evaluation does not depend on how many it plays, so runs
/// of two episodes are scored as runs of one (ppos_analyze --test-episodes 1). The paper's
/// protocol asks for its 100 (config/paper/base.yaml).
inline constexpr int kDefaultTestEpisodes = 1;

/// What a run does besides learning. Defaults are the trainer node's and train.launch's.
struct RunSettings {
  std::string task;                            ///< the task trained (checkpoint metadata)
  std::vector<std::string> reward_term_names;  ///< the simulator's (checkpoint metadata)
  std::string alpha_setting = "default";       ///< alpha as given (checkpoint metadata, log)
  std::string checkpoint_path;                 ///< "" : no checkpoint is written
  int checkpoint_every = 10;                   ///< updates between periodic checkpoints (0: none)
  /// Evaluations: `epochs` over the budget, or epochs of `steps_per_epoch` in its unit, each
  /// counting its own budget with per_epoch (the paper's trainer).
  core::EpochSchedule schedule{100, 0};
  int test_episodes = 0;  ///< per evaluation; 0: kDefaultTestEpisodes
  int test_threads = 2;   ///< threads stepping the test episodes
  /// Mean actions from fixed initial states, or the paper's sampled ones (PolicyEvaluator).
  evaluation::TestPolicy test_policy = evaluation::TestPolicy::kDeterministic;
  /// Of the test environments: the simulator's (the same Gym semantics as training).
  envs::TaskOptions task_options;
  /// Whether the test environments draw the task's domain randomisation too (a task file's
  /// `randomisation` block). Default: they run the nominal model (TaskOptions::randomise off),
  /// whatever the training environments do.
  bool randomise_tests = false;
  /// A resumed run's checkpoint metadata (ResumedAgent::metadata): the epochs it had run and
  /// evaluated (keys "evaluated_epoch", "epoch", "epoch_start", which save() writes; a
  /// checkpoint without them had every epoch so far evaluated). Empty for a new run.
  std::map<std::string, std::string> resumed_metadata;
  /// The run's progress file (ProgressFile); "" : none.
  std::string progress_path;
  /// Threads computing an update's gradients (core::PpoAgent::set_update_threads): results are
  /// bit-identical for any count, so it is not part of the learner's configuration.
  int update_threads = 1;
  /// Evaluations on a thread of their own, beside the training, of a snapshot of the policy
  /// taken when the epoch ended: on a machine with a core to spare (the trainer node's beside
  /// one simulator) they cost the run no wall-clock time. Every number is the same as in line
  /// (the test environments and their streams are the evaluator's alone, the snapshot is the
  /// policy the epoch ended with), and so is the order of the progress file's rows: an
  /// evaluation is waited for before the next update's row, checkpoint or the run's end. Such
  /// an evaluation is not abandoned when the run is stopped (its policy is gone by then). It
  /// runs at nice 19 (concurrency::use_lowest_priority()) on its one thread (test_threads is
  /// not used).
  bool background_evaluation = false;
  std::string model_dir;  ///< MJCF directory of the test environments ("" : the default)
  std::string log_name = "ppos_trainer";  ///< prefix of the log lines
};

/// Wall-clock seconds of a run by where they went, since its first step.
struct RunTimes {
  double simulator = 0.0;   ///< outside step(): simulating (ppos_train) or waiting on the
                            ///< simulator node and the transport (trainer node)
  double acting = 0.0;      ///< in step() but not updating: choosing actions, storing steps
  double updating = 0.0;    ///< PPO updates
  double evaluating = 0.0;  ///< test episodes (in the background: waiting for them)
  /// Background evaluations: their own time, beside the training (not part of total()).
  double evaluating_beside = 0.0;
  double total() const { return simulator + acting + updating + evaluating; }
  /// "simulator 12.3 s (45.1%), acting ..., updates ..., evaluations ..." and, with background
  /// evaluations, "; beside them, evaluations 4.1 s".
  std::string breakdown() const;
};

/// An evaluation that has ended (TrainingRun::take_evaluation()).
struct FinishedEvaluation {
  long epoch = 0;
  long env_steps = 0;       ///< the learner's when the epoch ended: its policy was evaluated
  long gradient_steps = 0;  ///< likewise
  evaluation::EvaluationResult result;
  bool interrupted = false;  ///< abandoned (should_stop): the epoch is still pending
  std::string error;         ///< why it failed ("" : it ran); the run goes on without it
};

/// Drives one run: see the file comment.
class TrainingRun {
 public:
  /// A run of `agent` (new, or from resume_agent()), with `num_envs` of the agent's
  /// environments giving `settings.reward_term_names.size()` reward terms per step. Builds
  /// the evaluator (test environments seeded with the learner's seed + 1000003) when the
  /// schedule has epochs. Throws std::invalid_argument for negative settings.
  TrainingRun(RunSettings settings, core::PpoAgent agent, LogSink log);
  /// Waits for a background evaluation (its outcome is dropped: save() or finish() first).
  ~TrainingRun();
  TrainingRun(const TrainingRun&) = delete;
  TrainingRun& operator=(const TrainingRun&) = delete;

  /// Takes one step of `block` (see core::OnlineTrainer::step(); block 0 in lockstep) and does
  /// the run's part: remembers the returns of the episodes that ended for the progress log,
  /// logs an update's line and writes the periodic checkpoint after it. The time between two
  /// steps of any blocks counts as the simulator's (the trainer had no observation to answer).
  /// The outcome is valid until the next call.
  const core::StepOutcome& step(int block, const core::EnvStepView& view);

  /// Runs the evaluation of `epoch` (StepOutcome::epoch, when evaluation_due) with the
  /// current policy, its normaliser statistics frozen, and logs its line. `observer` sees the
  /// steps of test episode 0 (see evaluation::StepObserver). Throws what the evaluator throws.
  /// `should_stop` is PolicyEvaluator::evaluate()'s: a run being stopped abandons the
  /// evaluation (EvaluationInterrupted); its checkpoint then says that the epoch still needs
  /// one (pending_evaluation()).
  evaluation::EvaluationResult evaluate(long epoch, const evaluation::StepObserver& observer = {},
                                        const std::function<bool()>& should_stop = {});
  /// The evaluation of `epoch` as RunSettings::background_evaluation says: in line (evaluate(),
  /// its outcome then ready for take_evaluation(), errors and interruption included), or
  /// started on a thread of its own with a snapshot of the policy, after waiting for the one
  /// before. In the background `observer` is called on that thread and `should_stop` is not
  /// asked.
  void start_evaluation(long epoch, evaluation::StepObserver observer = {},
                        const std::function<bool()>& should_stop = {});
  /// An evaluation that has ended and was not taken yet, oldest first; nothing when none has
  /// (a background one still running is not waited for).
  std::optional<FinishedEvaluation> take_evaluation();
  /// Waits for a background evaluation, if one runs; take_evaluation() then has it.
  void wait_for_evaluation();
  /// The epoch that ended without its evaluation (a run stopped or killed between an epoch's
  /// end and its evaluation's): the caller runs it first when the run goes on; 0 if none.
  long pending_evaluation() const {
    return evaluator_ && trainer_.last_epoch() > evaluated_epoch_ ? trainer_.last_epoch() : 0;
  }

  /// Ends the run: logs its totals and time breakdown and writes the final checkpoint.
  /// Returns false if the checkpoint could not be written (the error is logged).
  bool finish();

  /// Writes the checkpoint (the learner and the run's metadata) to `path`. Returns false and
  /// logs on failure; `message` (optional) says what happened.
  /// Waits for a background evaluation first, so that the checkpoint counts it.
  bool save(const std::string& path, std::string* message = nullptr);

  /// True if the next step of `block` may update, end an epoch or end the run: the caller that
  /// must stay responsive runs it where blocking is harmless.
  bool next_step_is_long(int block) const {
    return trainer_.next_step_updates(block) ||
           (evaluator_ && trainer_.next_step_ends_epoch(block));
  }
  bool finished() const { return trainer_.finished(); }

  /// "ppo on HalfCheetah (obs 17, act 6, 8 envs), alpha ..., budget ...; checkpoint ...".
  std::string describe() const;

  core::OnlineTrainer& trainer() { return trainer_; }
  const core::OnlineTrainer& trainer() const { return trainer_; }
  const core::PpoAgent& agent() const { return trainer_.agent(); }
  const RunSettings& settings() const { return settings_; }
  /// Null when the schedule has no epochs.
  const evaluation::PolicyEvaluator* evaluator() const { return evaluator_.get(); }
  /// Epochs in the current budget.
  long epochs() const;
  const RunTimes& times() const { return times_; }

 private:
  using Clock = std::chrono::steady_clock;
  void log_update(const core::UpdateStats& s);
  double mean_recent_return() const;
  /// Seconds since `since`.
  static double seconds_since(Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
  }

  RunSettings settings_;
  LogSink log_;
  core::OnlineTrainer trainer_;
  std::unique_ptr<evaluation::PolicyEvaluator> evaluator_;

  // Returns of the last kRecent episodes (a ring), for the progress log.
  static constexpr std::size_t kRecent = 20;
  std::array<double, kRecent> recent_{};
  std::size_t recent_count_ = 0, recent_next_ = 0;

  // Time breakdown: `outside_since_` is when the caller last got control back (a step or an
  // evaluation returned); the time from then to the next step() is the simulator's.
  bool started_ = false;
  Clock::time_point start_time_, outside_since_;
  long start_used_ = 0;       ///< budget used when the run (or its resumption) took its first step
  long start_env_steps_ = 0;  ///< environment steps then
  RunTimes times_;
  long evaluated_epoch_ = 0;  ///< the last epoch whose evaluation ran (saved in checkpoints)
  /// The background evaluation running, if any (RunSettings::background_evaluation).
  struct Running {
    FinishedEvaluation done;  ///< epoch and counters now; the result when it ends
    std::future<evaluation::EvaluationResult> result;
    Clock::time_point begin;
  };
  std::unique_ptr<Running> running_;
  std::deque<FinishedEvaluation> finished_;  ///< ended, not yet taken
  /// Records an evaluation that ran: evaluated epoch, progress row, log line.
  void complete(FinishedEvaluation& e, double seconds);
  std::unique_ptr<ProgressFile> progress_;
  EpisodeWindow episodes_since_update_;
};

/// The identity lines of `run`'s progress file (RunInfo's fields, then the configuration).
std::vector<std::string> progress_identity(const TrainingRun& run);

}  // namespace ppos::training
