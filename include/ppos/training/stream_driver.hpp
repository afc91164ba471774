#pragma once
/// @file
/// The trainer's side of the lockstep protocol, and every decision around it, without ROS: one
/// StreamDriver drives one training::TrainingRun from the observation messages of one or more
/// simulators, under the trainer node (over ROS) and ppos_train (an in-process EnvPool) alike.
/// It joins, drops and times out simulators, pairs each with its node, answers each step once
/// (and again only when the answer was lost), keeps the rollout shares and health figures,
/// predicts the long steps, runs the evaluations (recording test episodes) and the checkpoint
/// schedule, and ends the run. Each step() returns what happened; the caller publishes it:
///
///     StreamDriver driver(std::move(run), {"/ppos_sim"}, settings, log);
///     driver.join(0, info_of_the_simulator);
///     publish(driver.start());                   // a pending evaluation; the end at once
///     on each observation message m of simulator k:
///       const StepReport& r = driver.step(k, view_of(m));
///       publish(r);   // r.episodes, r.update, r.evaluations: as messages, a bag
///       if (r.send) send(k, r.actions);         // the answer (or the end: r.actions.finished)
///       if (r.request_reset) call_reset_service(k);
///
/// Lockstep (one simulator) is the case of one block: the driver steps the run's block 0; with
/// blocks, simulator k is the learner's block of its own (OnlineTrainer::add_block()).
///
/// Not thread-safe: one caller at a time (the node holds one mutex around every call).

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ppos/training/episode_recording.hpp"
#include "ppos/training/lockstep_stream.hpp"
#include "ppos/training/log_sink.hpp"
#include "ppos/training/trainer_health.hpp"
#include "ppos/training/training_run.hpp"

namespace ppos::training {

/// Nanoseconds of the steady clock (CLOCK_MONOTONIC, as ros::SteadyTime): the time base of
/// every `_ns` argument.
std::int64_t steady_ns();

/// A read-only array: `size` values from `data` (nullptr when empty).
template <typename T>
struct ArrayView {
  const T* data = nullptr;
  std::size_t size = 0;
  ArrayView() = default;
  ArrayView(const T* d, std::size_t n) : data(d), size(n) {}
  template <typename Container>
  ArrayView(const Container& c) : data(c.data()), size(c.size()) {}  // NOLINT: a view of it
};

/// What a simulator runs, as its env_info says.
struct SimulatorInfo {
  std::string node;  ///< its caller id: observations of other publishers are refused ("": any)
  std::string task;
  int obs_dim = 0, act_dim = 0, num_envs = 0;
  std::vector<double> action_low, action_high;
  std::vector<std::string> reward_term_names;
  std::string task_options;  ///< envs::to_text() of its TaskOptions ("": the defaults)
  /// Its task's randomised parameters (EnvPool::episode_parameter_names()): the columns of
  /// ObservationView::episode_parameters, the names of its episodes' parameter values.
  std::vector<std::string> parameter_names;
};

/// The content of one observation message (ppos/EnvObservation) and its delivery.
struct ObservationView {
  std::string publisher;     ///< caller id of the message's publisher
  std::string actions_from;  ///< the node whose actions produced the step ("": not said)
  std::uint64_t session = 0, step = 0;
  bool is_reset = false;
  std::string task;
  std::uint32_t num_envs = 0, obs_dim = 0;
  ArrayView<double> observations, rewards, reward_terms, final_observations;
  ArrayView<std::uint8_t> terminated, truncated;
  /// [num_envs x parameter_names.size()] of the simulator's info (StepBatch::episode_parameters):
  /// where an episode ended, the values it ran with.
  ArrayView<double> episode_parameters;
  std::int64_t received_ns = 0;    ///< steady time it arrived (0: now)
  bool delivering_thread = false;  ///< handled in the thread that delivered it (roscpp's network
                                   ///< thread): a long step there blocks reading (health)
};

/// The learner's view of a well-formed observation message (its sizes those of its simulator):
/// what StreamDriver::step() passes on to TrainingRun::step() for the next step of a stream.
core::EnvStepView to_step_view(const ObservationView& m);

/// The content of an action message for a simulator (ppos/EnvAction).
struct ActionsOut {
  std::uint64_t session = 0, step = 0;  ///< the observation answered
  int num_envs = 0, act_dim = 0;
  /// [num_envs x act_dim] row-major, valid until the next call of the driver; nullptr with
  /// `finished`.
  const double* actions = nullptr;
  bool finished = false;  ///< the run is over: no more actions come, the simulator may end
};

/// What became of an observation message.
enum class Verdict {
  kAnswered,             ///< stepped; `actions` answer it
  kResent,               ///< a copy of the step answered last, received after the answer went
                         ///< out: the answer was lost, `actions` is it again
  kIgnored,              ///< a late copy of a step already answered, or a step after the end
  kRefusedForeign,       ///< from another publisher than the simulator's node
  kRefusedOtherTrainer,  ///< a step produced by another node's actions (two trainers answer
                         ///< the simulator): not learned from
  kMalformed,            ///< another task or size than the simulator's: ignored
  kRefusedStep,          ///< the learner refused it (bad data): the stream waits for a reset
  kEnded,                ///< the run is over: answered with `actions.finished`
};

/// An evaluation that ran.
struct EvaluationReport {
  long epoch = 0;                          ///< 1 for the first
  long env_steps = 0, gradient_steps = 0;  ///< the learner's when its epoch ended
  evaluation::EvaluationResult result;
  /// Test episode 0, step by step, when this evaluation was recorded (else null).
  std::shared_ptr<const EpisodeRecording> recording;
};

/// Everything one call of the driver did. Valid until the next call.
struct StepReport {
  int sim = -1;  ///< the simulator whose message it was (-1: start())
  Verdict verdict = Verdict::kIgnored;
  /// Send `actions` to the simulator (an answer, a resend, or the end).
  bool send = false;
  ActionsOut actions;
  /// Ask the simulator for fresh episodes (its reset service): its stream cannot go on.
  bool request_reset = false;
  /// The episodes that ended at this step.
  const core::EpisodeSummary* episodes = nullptr;
  int num_episodes = 0;
  /// The update that ran, with the collection rate and its time (StepOutcome), and the run's
  /// time breakdown after it.
  const core::UpdateStats* update = nullptr;
  double steps_per_second = 0.0, update_seconds = 0.0;
  RunTimes times;
  /// The evaluations that ended at this step, oldest first: an epoch's that ended here or,
  /// with background evaluations, earlier (two when the last epoch's follows the one before
  /// at the run's end), or start()'s pending one.
  std::vector<EvaluationReport> evaluations;
  /// An evaluation that was abandoned (the run is being stopped): it is still pending.
  bool evaluation_interrupted = false;
  /// The run has just ended: its totals logged, its final checkpoint written (or the error
  /// in health().error).
  bool run_over = false;
  bool final_checkpoint = false;  ///< with run_over: the final checkpoint was written

  const core::EpisodeSummary* begin() const { return episodes; }
  const core::EpisodeSummary* end() const { return episodes + num_episodes; }
};

/// How the driver runs besides the learner's settings (TrainingRun's).
struct DriverSettings {
  /// Each simulator is a block of the learner (K > 1 simulators, or one of another width than
  /// a resumed learner's); false: the one simulator steps the learner's own block in lockstep.
  bool blocks = false;
  double sim_timeout = 5.0;    ///< blocks: seconds of unanswered actions before a drop
  double stall_warning = 5.0;  ///< seconds without an observation before a warning
  /// Record test episode 0 of every record_every-th evaluation (StepReport::recording).
  bool record_episodes = false;
  int record_every = 10;
  /// Answer the steps that come after the run's end with ActionsOut::finished (the simulators
  /// end); false: leave them unanswered.
  bool end_simulators = true;
  /// The trainer's own caller id: a step whose actions_from names another node is refused
  /// ("": not checked).
  std::string self;
  /// Asked during evaluations: true abandons them (EvaluationInterrupted, the run being
  /// stopped). Empty: never.
  std::function<bool()> should_stop;
};

/// See the file comment.
class StreamDriver {
 public:
  /// Drives `run` from the simulators named `simulators` (their namespaces, in the order of
  /// their indices), none joined yet. Throws std::invalid_argument for a name listed twice or
  /// bad settings.
  StreamDriver(std::unique_ptr<TrainingRun> run, std::vector<std::string> simulators,
               DriverSettings settings, LogSink log);

  int num_simulators() const { return static_cast<int>(sims_.size()); }
  const std::string& simulator_name(int sim) const;
  bool joined(int sim) const;
  const SimulatorInfo& simulator_info(int sim) const;
  /// Takes simulator `sim` in with what its env_info said: the first one sets the task, the
  /// others must run the same (std::invalid_argument naming both otherwise, also recorded as
  /// its health's error). With blocks, it becomes a block of the learner (throws what
  /// OnlineTrainer::add_block() throws).
  void join(int sim, SimulatorInfo info);
  /// Records why simulator `sim` cannot join ("": it can), for its health.
  void refuse(int sim, const std::string& why);

  /// Called once, after the first join: runs the evaluation that a stopped run left pending,
  /// and ends a run whose budget is spent already.
  const StepReport& start();
  /// Waits for an evaluation running beside the training (RunSettings::background_evaluation)
  /// and reports it: a caller that stops a run records this before it saves and closes its
  /// bags, so that nothing computed is lost. Nothing to report when none runs.
  const StepReport& settle();
  /// One observation message of simulator `sim` (joined): see StepReport.
  const StepReport& step(int sim, const ObservationView& view);
  /// Drops the simulators that left their actions unanswered for sim_timeout (blocks), warns
  /// about the silent ones, at steady time `now_ns` (a watchdog calls it every second).
  void check_timeouts(std::int64_t now_ns);
  /// True if the next step of simulator `sim` may update, end an epoch or end the run
  /// (TrainingRun::next_step_is_long()): a caller that must stay responsive runs it elsewhere.
  bool next_step_is_long(int sim) const;
  /// Counts a long step of `sim` that its delivering thread handed elsewhere (health).
  void count_deferred(int sim);

  bool finished() const { return run_->finished(); }
  /// Records an error that stopped training (health().error).
  void set_error(const std::string& error) { run_health_.error = error; }
  /// The health of simulator `sim` and of the run, at steady time `now_ns` (the run's period
  /// figures count from the previous call).
  SimulatorHealth simulator_health(int sim, std::int64_t now_ns) const;
  TrainerHealth health(std::int64_t now_ns);
  /// Observations refused as foreign (all simulators), and steps refused as driven by another
  /// node.
  std::uint64_t refused_foreign() const;
  std::uint64_t refused_other_trainer() const;

  TrainingRun& run() { return *run_; }
  const TrainingRun& run() const { return *run_; }
  const DriverSettings& settings() const { return settings_; }

 private:
  struct Simulator {
    std::string name;
    bool known = false;
    SimulatorInfo info;
    int block = 0;  ///< its block of the learner
    LockstepStream stream;
    std::vector<double> last_actions;  ///< the last answer sent, for a resend
    SimulatorHealth health;
    std::int64_t actions_sent_ns = -1;  ///< when its last actions went out (-1: none pending)
    std::int64_t last_obs_ns = 0;       ///< when its last observation arrived
    bool dropped = false;               ///< dropped for its silence, not yet back
    bool stalled = false;               ///< warned about its silence
  };

  Simulator& at(int sim);
  const Simulator& at(int sim) const;
  void check_same_task(const Simulator& s) const;
  /// A log line at most every 5 s per `key` (the rest counted in the next one).
  void throttled(LogLevel level, const std::string& key, const std::string& line);
  /// Starts the evaluation of `epoch` (TrainingRun::start_evaluation()); one that has ended
  /// goes into report_ (logged; an error leaves the run going).
  void evaluate(long epoch);
  /// Puts the evaluations that have ended into report_.
  void deliver_evaluations();
  /// Ends the run (final checkpoint) into report_.
  void finish();
  /// The answer of `s` to step (session, step): its last actions, or the end.
  void answer(Simulator& s, std::uint64_t session, std::uint64_t step, const double* actions,
              bool finished);

  std::unique_ptr<TrainingRun> run_;
  DriverSettings settings_;
  LogSink log_;
  std::deque<Simulator> sims_;  ///< a deque: LockstepStream is not movable
  int reference_ = -1;          ///< the first simulator joined: its task is the run's
  StepReport report_;
  /// The recording of a running evaluation (`recording_epoch_`), filled by its observer (on
  /// the evaluation's thread in the background).
  std::shared_ptr<EpisodeRecording> recording_next_;
  long recording_epoch_ = 0;
  TrainerHealth run_health_;  ///< test return and error, kept up to date
  long reported_env_steps_ = 0;
  std::int64_t reported_at_ns_ = 0;
  long started_budget_ = 0;
  std::int64_t started_at_ns_ = 0;
  struct Throttle {
    std::string key;
    std::int64_t last_ns = 0;
    long suppressed = 0;
  };
  std::vector<Throttle> throttles_;
};

}  // namespace ppos::training
