#include "ppos/training/training_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "ppos/concurrency/lowest_priority.hpp"
#include "ppos/core/checkpoint.hpp"
#include "ppos/core/deterministic_policy.hpp"

namespace ppos::training {

namespace {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char out[32];
  if (s >= 3600) {
    std::snprintf(out, sizeof(out), "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(out, sizeof(out), "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(out, sizeof(out), "%lds", s);
  }
  return out;
}

/// printf into a std::string (the log lines are short).
template <typename... Args>
std::string format(const char* fmt, Args... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer), fmt, args...);
  return buffer;
}

/// How the progress log names an amount of the budget's unit.
const char* unit_words(const core::PpoConfig& config) {
  return budget_unit_name(config) == "gradient_steps" ? "gradient steps" : "steps";
}

}  // namespace

std::string budget_unit_name(const core::PpoConfig& config) {
  return core::to_string(config.budget_unit);  // "env_steps" or "gradient_steps"
}

std::string RunTimes::breakdown() const {
  const double all = total();
  const auto part = [&](const char* name, double s) {
    return format("%s %.1f s (%.1f%%)", name, s, all > 0.0 ? 100.0 * s / all : 0.0);
  };
  std::string out = part("simulator", simulator) + ", " + part("acting", acting) + ", " +
                    part("updates", updating) + ", " + part("evaluations", evaluating);
  if (evaluating_beside > 0.0)
    out += format("; beside them, evaluations %.1f s", evaluating_beside);
  return out;
}

TrainingRun::TrainingRun(RunSettings settings, core::PpoAgent agent, LogSink log)
    : settings_(std::move(settings)),
      log_(std::move(log)),
      trainer_(std::move(agent), static_cast<int>(settings_.reward_term_names.size()),
               settings_.schedule) {
  if (settings_.checkpoint_every < 0 || settings_.test_episodes < 0 || settings_.test_threads < 1 ||
      settings_.update_threads < 1) {
    throw std::invalid_argument(
        "TrainingRun: checkpoint_every and test_episodes must be >= 0, test_threads and "
        "update_threads >= 1");
  }
  // Not saved in checkpoints: a resumed agent comes back with one thread.
  trainer_.agent().set_update_threads(settings_.update_threads);
  if (!log_) log_ = [](LogLevel, const std::string&) {};
  if (settings_.schedule.enabled()) {
    const int episodes =
        settings_.test_episodes > 0 ? settings_.test_episodes : kDefaultTestEpisodes;
    envs::TaskOptions test_options = settings_.task_options;
    test_options.randomise = test_options.randomise && settings_.randomise_tests;
    // Beside the training, on the evaluation's own thread only: workers of its pool would spin
    // on the cores the training uses (results do not depend on the count).
    const int test_threads = settings_.background_evaluation ? 1 : settings_.test_threads;
    evaluator_ = std::make_unique<evaluation::PolicyEvaluator>(
        settings_.task, episodes, test_threads, trainer_.agent().config().seed + 1000003ULL,
        settings_.model_dir, test_options, settings_.test_policy);
  }
  const auto metadata = [&](const char* key) -> long {
    const auto it = settings_.resumed_metadata.find(key);
    if (it == settings_.resumed_metadata.end()) return -1;
    try {
      return std::stol(it->second);
    } catch (const std::exception&) {
      throw std::invalid_argument(std::string("TrainingRun: checkpoint metadata ") + key + " '" +
                                  it->second + "' is not a number");
    }
  };
  if (settings_.schedule.per_epoch &&
      trainer_.agent().config().budget_unit != core::BudgetUnit::kGradientSteps) {
    // Epochs then end at updates only, where the learner's rollout is empty.
    throw std::invalid_argument(
        "TrainingRun: per-epoch counting (epoch_counting per_epoch) counts gradient steps, as "
        "Tianshou's trainer did: it needs budget_unit gradient_steps");
  }
  if (settings_.schedule.per_epoch && trainer_.agent().budget_used() > 0) {
    if (metadata("epoch") < 0 || metadata("epoch_start") < 0) {
      throw std::invalid_argument(
          "TrainingRun: the checkpoint does not say which epoch it is in (metadata epoch and "
          "epoch_start), which per-epoch counting needs to go on");
    }
    trainer_.restore_epochs(metadata("epoch"), metadata("epoch_start"));
  }
  const long evaluated = metadata("evaluated_epoch");
  evaluated_epoch_ = evaluated >= 0 ? evaluated : trainer_.last_epoch();
  if (!settings_.progress_path.empty()) {
    progress_ = std::make_unique<ProgressFile>(settings_.progress_path, progress_identity(*this),
                                               trainer_.agent().updates(), evaluated_epoch_);
  }
}

TrainingRun::~TrainingRun() {
  if (running_ && running_->result.valid()) running_->result.wait();
}

std::vector<std::string> progress_identity(const TrainingRun& run) {
  const core::PpoAgent& agent = run.agent();
  const core::PpoConfig& config = agent.config();
  const RunSettings& settings = run.settings();
  char alpha[32];
  std::snprintf(alpha, sizeof(alpha), "%.17g", agent.alpha());
  std::vector<std::string> lines = {
      "task: " + settings.task,
      "method: " + core::to_string(config.method),
      std::string("alpha: ") + alpha,
      "alpha_setting: " + settings.alpha_setting,
      "seed: " + std::to_string(config.seed),
      "total_steps: " + std::to_string(config.total_steps),
      "budget_unit: " + budget_unit_name(config),
      "obs_dim: " + std::to_string(agent.obs_dim()),
      "act_dim: " + std::to_string(agent.act_dim()),
      "num_envs: " + std::to_string(agent.num_envs()),
      "ppos_version: " + std::string(PPOS_VERSION),
      "test_policy: " + evaluation::to_string(settings.test_policy),
      "test_episodes: " + std::to_string(run.evaluator() ? run.evaluator()->episodes() : 0),
      "epochs: " + std::to_string(run.epochs()),
      std::string("epoch_counting: ") + (settings.schedule.per_epoch ? "per_epoch" : "run"),
  };
  std::stringstream options(envs::to_text(settings.task_options));
  for (std::string line; std::getline(options, line);) {
    const auto eq = line.find(" = ");
    lines.push_back("task." + line.substr(0, eq) + ": " + line.substr(eq + 3));
  }
  // Only for a task that randomises (the C++ tasks' identities read as before).
  if (run.evaluator() && run.evaluator()->pool().num_episode_parameters() > 0) {
    lines.push_back(std::string("task.randomise_tests: ") +
                    (settings.randomise_tests ? "true" : "false"));
  }
  std::stringstream text(config.to_text());
  for (std::string line; std::getline(text, line);) {
    const auto eq = line.find(" = ");
    lines.push_back("config." + line.substr(0, eq) + ": " + line.substr(eq + 3));
  }
  return lines;
}

long TrainingRun::epochs() const {
  return settings_.schedule.epochs_in(trainer_.agent().config().total_steps);
}

const core::StepOutcome& TrainingRun::step(int block, const core::EnvStepView& view) {
  const Clock::time_point begin = Clock::now();
  if (!started_) {
    started_ = true;
    start_time_ = begin;
    start_used_ = trainer_.agent().budget_used();
    start_env_steps_ = trainer_.agent().env_steps();
  } else {
    times_.simulator += std::chrono::duration<double>(begin - outside_since_).count();
  }
  // A refused step (it throws) counts as acting: the time is the learner's either way.
  struct Account {
    TrainingRun& run;
    Clock::time_point begin;
    double update_seconds = 0.0;
    double waited_seconds = 0.0;  // for a background evaluation
    ~Account() {
      run.outside_since_ = Clock::now();
      run.times_.updating += update_seconds;
      run.times_.evaluating += waited_seconds;
      run.times_.acting += std::chrono::duration<double>(run.outside_since_ - begin).count() -
                           update_seconds - waited_seconds;
    }
  } account{*this, begin};

  const core::StepOutcome& out = trainer_.step(block, view);
  for (const core::EpisodeSummary& e : out) {
    ++episodes_since_update_.count;
    episodes_since_update_.return_sum += e.episode_return;
    episodes_since_update_.length_sum += static_cast<double>(e.length);
    recent_[recent_next_] = e.episode_return;
    recent_next_ = (recent_next_ + 1) % kRecent;
    recent_count_ = std::min(recent_count_ + 1, kRecent);
  }
  if (out.update) {
    account.update_seconds = out.update_seconds;
    if (running_) {
      // The evaluation's row comes before the update's, as in line (its counters are the
      // epoch's), and the periodic checkpoint below counts it.
      const Clock::time_point wait_begin = Clock::now();
      wait_for_evaluation();
      account.waited_seconds = seconds_since(wait_begin);
    }
    log_update(*out.update);
    if (progress_) {
      progress_->add_update(*out.update, out.steps_per_second, out.update_seconds, times_,
                            episodes_since_update_);
    }
    episodes_since_update_ = EpisodeWindow{};
    if (settings_.checkpoint_every > 0 &&
        out.update->update_index % settings_.checkpoint_every == 0)
      save(settings_.checkpoint_path);
  }
  return out;
}

double TrainingRun::mean_recent_return() const {
  if (recent_count_ == 0) return std::nan("");
  double sum = 0.0;
  for (std::size_t k = 0; k < recent_count_; ++k) sum += recent_[k];
  return sum / static_cast<double>(recent_count_);
}

void TrainingRun::log_update(const core::UpdateStats& s) {
  const core::PpoConfig& config = trainer_.agent().config();
  const long total = config.total_steps;
  const long used = trainer_.agent().budget_used();
  const bool env_unit = budget_unit_name(config) == "env_steps";
  const double elapsed = seconds_since(start_time_);
  // Environment steps per second over the run; the time left from the budget's pace.
  const double rate = elapsed > 0 ? (s.env_steps - start_env_steps_) / elapsed : 0.0;
  const double pace = elapsed > 0 ? (used - start_used_) / elapsed : 0.0;
  const double all = times_.total();  // up to the previous step
  const auto share = [&](double x) { return all > 0.0 ? 100.0 * x / all : 0.0; };
  const std::string other_counter = env_unit ? format("%ld gradient steps", s.gradient_steps)
                                             : format("%ld env steps", s.env_steps);
  log_(LogLevel::kInfo,
       format("%s: %ld/%ld %s (%.1f%%) | %s | %.0f steps/s | %s left | return %.2f (last %zu) | "
              "entropy %.3f | clip %.3f | max|r-1| %.3f | time sim %.0f%% act %.0f%% update %.0f%% "
              "eval %.0f%%",
              settings_.log_name.c_str(), used, total, unit_words(config), 100.0 * used / total,
              other_counter.c_str(), rate,
              format_duration(pace > 0 ? (total - used) / pace : NAN).c_str(), mean_recent_return(),
              recent_count_, s.entropy, s.clip_fraction, s.max_ratio_deviation,
              share(times_.simulator), share(times_.acting), share(times_.updating),
              share(times_.evaluating)));
}

evaluation::EvaluationResult TrainingRun::evaluate(long epoch,
                                                   const evaluation::StepObserver& observer,
                                                   const std::function<bool()>& should_stop) {
  if (!evaluator_) throw std::logic_error("TrainingRun::evaluate: the schedule has no epochs");
  wait_for_evaluation();  // one evaluator, one evaluation at a time, in order
  const Clock::time_point begin = Clock::now();
  struct Account {
    TrainingRun& run;
    Clock::time_point begin;
    ~Account() {
      run.outside_since_ = Clock::now();
      run.times_.evaluating += std::chrono::duration<double>(run.outside_since_ - begin).count();
    }
  } account{*this, begin};
  if (started_) times_.simulator += std::chrono::duration<double>(begin - outside_since_).count();
  const core::PpoAgent& agent = trainer_.agent();
  core::DeterministicPolicy policy(agent);  // normaliser statistics frozen as they are now
  FinishedEvaluation e;
  e.epoch = epoch;
  e.env_steps = agent.env_steps();
  e.gradient_steps = agent.gradient_steps();
  e.result = evaluator_->evaluate(policy, observer, should_stop);
  complete(e, seconds_since(begin));
  return std::move(e.result);
}

void TrainingRun::complete(FinishedEvaluation& e, double seconds) {
  evaluated_epoch_ = std::max(evaluated_epoch_, e.epoch);
  if (progress_) progress_->add_evaluation(e.epoch, e.env_steps, e.gradient_steps, e.result);
  log_(LogLevel::kInfo,
       format("%s: epoch %ld/%ld at %ld steps, %ld gradient steps: test return %.2f +- %.2f over "
              "%zu episodes (%.2f s%s)",
              settings_.log_name.c_str(), e.epoch, epochs(), e.env_steps, e.gradient_steps,
              e.result.mean_return, e.result.std_return, e.result.returns.size(), seconds,
              running_ ? ", beside the training" : ""));
}

void TrainingRun::start_evaluation(long epoch, evaluation::StepObserver observer,
                                   const std::function<bool()>& should_stop) {
  // The epoch's counters: an evaluation, in line or beside, leaves the learner as it is.
  const core::PpoAgent& agent = trainer_.agent();
  FinishedEvaluation e;
  e.epoch = epoch;
  e.env_steps = agent.env_steps();
  e.gradient_steps = agent.gradient_steps();
  if (!settings_.background_evaluation || !evaluator_) {
    try {
      e.result = evaluate(epoch, observer, should_stop);
    } catch (const evaluation::EvaluationInterrupted& x) {
      e.interrupted = true;
      e.error = x.what();
    } catch (const std::exception& x) {
      e.error = x.what();
    }
    finished_.push_back(std::move(e));
    return;
  }
  wait_for_evaluation();
  auto running = std::make_unique<Running>();
  running->done = std::move(e);
  running->begin = Clock::now();
  // The snapshot is the thread's own; the evaluator is touched by nothing else until it ends.
  running->result = std::async(
      std::launch::async, [evaluator = evaluator_.get(), policy = core::DeterministicPolicy(agent),
                           observer = std::move(observer)]() mutable {
        concurrency::use_lowest_priority();  // the training's threads come first
        return evaluator->evaluate(policy, observer);
      });
  running_ = std::move(running);
}

void TrainingRun::wait_for_evaluation() {
  if (!running_) return;
  FinishedEvaluation e = std::move(running_->done);
  try {
    e.result = running_->result.get();
  } catch (const std::exception& x) {
    e.error = x.what();
  }
  const double seconds = seconds_since(running_->begin);
  times_.evaluating_beside += seconds;
  if (e.error.empty()) complete(e, seconds);
  running_.reset();
  finished_.push_back(std::move(e));
}

std::optional<FinishedEvaluation> TrainingRun::take_evaluation() {
  if (running_ && running_->result.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    wait_for_evaluation();
  }
  if (finished_.empty()) return std::nullopt;
  FinishedEvaluation e = std::move(finished_.front());
  finished_.pop_front();
  return e;
}

bool TrainingRun::finish() {
  wait_for_evaluation();
  const core::PpoAgent& agent = trainer_.agent();
  log_(LogLevel::kInfo,
       format("%s: done: %ld steps, %ld gradient steps, %ld updates, %ld episodes in %.1f s",
              settings_.log_name.c_str(), agent.env_steps(), agent.gradient_steps(),
              agent.updates(), trainer_.episodes(), started_ ? seconds_since(start_time_) : 0.0));
  log_(LogLevel::kInfo, settings_.log_name + ": time: " + times_.breakdown());
  if (settings_.checkpoint_path.empty()) return true;
  std::string message;
  const bool ok = save(settings_.checkpoint_path, &message);
  if (ok) log_(LogLevel::kInfo, settings_.log_name + ": " + message);
  return ok;
}

bool TrainingRun::save(const std::string& path, std::string* message) {
  if (path.empty()) return false;
  wait_for_evaluation();
  const core::PpoAgent& agent = trainer_.agent();
  try {
    std::string names;
    for (const auto& t : settings_.reward_term_names) names += (names.empty() ? "" : ",") + t;
    core::save_checkpoint(path, agent,
                          {{"task", settings_.task},
                           {"method", core::to_string(agent.config().method)},
                           {"alpha_setting", settings_.alpha_setting},
                           {"reward_term_names", names},
                           {"evaluated_epoch", std::to_string(evaluated_epoch_)},
                           {"epoch", std::to_string(trainer_.last_epoch())},
                           {"epoch_start", std::to_string(trainer_.epoch_start())}});
    if (message)
      *message =
          "checkpoint written to " + path + " at " + std::to_string(agent.env_steps()) + " steps";
    return true;
  } catch (const std::exception& e) {
    log_(LogLevel::kError, settings_.log_name + ": " + e.what());
    if (message) *message = e.what();
    return false;
  }
}

std::string TrainingRun::describe() const {
  const core::PpoAgent& agent = trainer_.agent();
  const core::PpoConfig& config = agent.config();
  return format(
      "%s: %s on %s (obs %d, act %d, %d envs), alpha %.4f (%s), eps %.2f, seed %llu, budget %ld "
      "%s; checkpoint %s",
      settings_.log_name.c_str(), core::to_string(config.method).c_str(), settings_.task.c_str(),
      agent.obs_dim(), agent.act_dim(), agent.num_envs(), agent.alpha(),
      settings_.alpha_setting.c_str(), config.eps, static_cast<unsigned long long>(config.seed),
      config.total_steps, unit_words(config),
      settings_.checkpoint_path.empty() ? "none" : settings_.checkpoint_path.c_str());
}

}  // namespace ppos::training
