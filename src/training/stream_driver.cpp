#include "ppos/training/stream_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>

namespace ppos::training {

namespace {

/// Seconds between two steady times.
double seconds(std::int64_t from_ns, std::int64_t to_ns) {
  return 1e-9 * static_cast<double>(to_ns - from_ns);
}

std::string hex(std::uint64_t value) {
  char text[32];
  std::snprintf(text, sizeof text, "%llx", static_cast<unsigned long long>(value));
  return text;
}

std::string with_decimals(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

constexpr double kThrottleSeconds = 5.0;

}  // namespace

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

core::EnvStepView to_step_view(const ObservationView& m) {
  core::EnvStepView v;
  v.is_reset = m.is_reset;
  v.observations = m.observations.data;
  if (!m.is_reset) {
    v.rewards = m.rewards.data;
    v.terminated = m.terminated.data;
    v.truncated = m.truncated.data;
    v.final_observations = m.final_observations.data;
    v.reward_terms = m.reward_terms.size > 0 ? m.reward_terms.data : nullptr;
    // The row width is the view's own: the sizes of a well-formed message add up.
    if (m.episode_parameters.size > 0 && m.num_envs > 0) {
      v.episode_parameters = m.episode_parameters.data;
      v.num_episode_parameters = static_cast<int>(m.episode_parameters.size / m.num_envs);
    }
  }
  return v;
}

StreamDriver::StreamDriver(std::unique_ptr<TrainingRun> run, std::vector<std::string> simulators,
                           DriverSettings settings, LogSink log)
    : run_(std::move(run)), settings_(std::move(settings)), log_(std::move(log)) {
  if (!run_) throw std::invalid_argument("StreamDriver: no run");
  if (!log_) log_ = [](LogLevel, const std::string&) {};
  if (simulators.empty()) throw std::invalid_argument("StreamDriver: no simulator");
  if (!settings_.blocks && simulators.size() > 1) {
    throw std::invalid_argument("StreamDriver: several simulators need blocks");
  }
  const std::int64_t now = steady_ns();
  for (std::string& name : simulators) {
    for (const Simulator& other : sims_) {
      if (other.name == name) throw std::invalid_argument("StreamDriver: " + name + " twice");
    }
    Simulator& s = sims_.emplace_back();
    s.name = std::move(name);
    s.health.ns = s.name;
    s.last_obs_ns = now;
  }
  const core::PpoAgent& agent = run_->agent();
  reported_env_steps_ = agent.env_steps();
  started_budget_ = agent.budget_used();
  reported_at_ns_ = started_at_ns_ = now;
}

StreamDriver::Simulator& StreamDriver::at(int sim) {
  return const_cast<Simulator&>(static_cast<const StreamDriver&>(*this).at(sim));
}

const StreamDriver::Simulator& StreamDriver::at(int sim) const {
  if (sim < 0 || sim >= num_simulators()) {
    throw std::out_of_range("StreamDriver: no simulator " + std::to_string(sim));
  }
  return sims_[static_cast<std::size_t>(sim)];
}

const std::string& StreamDriver::simulator_name(int sim) const {
  return at(sim).name;
}

bool StreamDriver::joined(int sim) const {
  return at(sim).known;
}

const SimulatorInfo& StreamDriver::simulator_info(int sim) const {
  return at(sim).info;
}

void StreamDriver::check_same_task(const Simulator& s) const {
  const SimulatorInfo& e = s.info;
  const SimulatorInfo& ref = sims_[static_cast<std::size_t>(reference_)].info;
  const auto mismatch = [&](const std::string& what) {
    return std::invalid_argument(run_->settings().log_name + ": simulator " + s.name + " runs " +
                                 what + "; the trainer learns " + ref.task + " (obs " +
                                 std::to_string(ref.obs_dim) + ", act " +
                                 std::to_string(ref.act_dim) + ") of the first simulator: all " +
                                 "simulators must run the same task");
  };
  if (e.task != ref.task) throw mismatch("task " + e.task);
  if (e.obs_dim != ref.obs_dim || e.act_dim != ref.act_dim) {
    throw mismatch("obs " + std::to_string(e.obs_dim) + ", act " + std::to_string(e.act_dim));
  }
  if (e.action_low != ref.action_low || e.action_high != ref.action_high) {
    throw mismatch("other action bounds");
  }
  if (e.reward_term_names != ref.reward_term_names) throw mismatch("other reward terms");
}

void StreamDriver::join(int sim, SimulatorInfo info) {
  Simulator& s = at(sim);
  if (s.known) return;
  s.info = std::move(info);
  try {
    if (reference_ >= 0) check_same_task(s);
    if (settings_.blocks) s.block = run_->trainer().add_block(s.info.num_envs);
  } catch (const std::exception& e) {
    s.health.error = e.what();
    throw;
  }
  s.known = true;
  s.stream.set_publisher(s.info.node);
  s.health.node = s.info.node;
  s.health.error.clear();
  s.last_obs_ns = steady_ns();
  if (reference_ < 0) reference_ = sim;
}

void StreamDriver::refuse(int sim, const std::string& why) {
  at(sim).health.error = why;
}

void StreamDriver::throttled(LogLevel level, const std::string& key, const std::string& line) {
  const std::int64_t now = steady_ns();
  auto it = std::find_if(throttles_.begin(), throttles_.end(),
                         [&](const Throttle& t) { return t.key == key; });
  if (it == throttles_.end()) {
    throttles_.push_back({key, now, 0});
  } else if (seconds(it->last_ns, now) < kThrottleSeconds) {
    ++it->suppressed;
    return;
  } else {
    it->last_ns = now;
    it->suppressed = 0;
  }
  log_(level, run_->settings().log_name + ": " + line);
}

const StepReport& StreamDriver::start() {
  report_ = StepReport{};
  if (const long pending = run_->pending_evaluation(); pending > 0) evaluate(pending);
  if (run_->finished() && !report_.evaluation_interrupted) finish();
  return report_;
}

const StepReport& StreamDriver::settle() {
  report_ = StepReport{};
  run_->wait_for_evaluation();
  deliver_evaluations();
  return report_;
}

void StreamDriver::answer(Simulator& s, std::uint64_t session, std::uint64_t step,
                          const double* actions, bool finished) {
  report_.send = true;
  report_.actions.session = session;
  report_.actions.step = step;
  report_.actions.num_envs = s.info.num_envs;
  report_.actions.act_dim = s.info.act_dim;
  report_.actions.actions = finished ? nullptr : actions;
  report_.actions.finished = finished;
}

const StepReport& StreamDriver::step(int sim, const ObservationView& m) {
  report_ = StepReport{};
  report_.sim = sim;
  Simulator& s = at(sim);
  const std::string& name = run_->settings().log_name;
  if (!s.known) return report_;
  const std::int64_t received = m.received_ns != 0 ? m.received_ns : steady_ns();
  if (!s.stream.accepts(m.publisher)) {
    // Anyone can publish on the topic: forged steps would be learned from, and their
    // episodes published as the simulator's.
    report_.verdict = Verdict::kRefusedForeign;
    throttled(LogLevel::kWarn, "foreign " + s.name,
              "refused an observation published by " + m.publisher + " (session " + hex(m.session) +
                  " step " + std::to_string(m.step) + "): the simulator is " +
                  s.stream.publisher() + "; " + std::to_string(s.stream.refused_foreign()) +
                  " refused so far");
    return report_;
  }
  s.last_obs_ns = received;
  if (s.stalled) {
    s.stalled = false;
    log_(LogLevel::kInfo, name + ": the simulator " + s.name + " answers again");
  }
  const std::size_t n = static_cast<std::size_t>(s.info.num_envs);
  const std::size_t d = static_cast<std::size_t>(s.info.obs_dim);
  if (m.task != s.info.task || m.num_envs != n || m.obs_dim != d || m.observations.size != n * d) {
    report_.verdict = Verdict::kMalformed;
    throttled(LogLevel::kError, "size " + s.name,
              "ignoring an observation of " + m.task + " x " + std::to_string(m.num_envs) +
                  " (obs " + std::to_string(m.obs_dim) + ", " +
                  std::to_string(m.observations.size) + " values) from " + s.name + "; training " +
                  s.info.task + " x " + std::to_string(n) + " (obs " + std::to_string(d) + ")");
    return report_;
  }
  if (!m.is_reset && !m.actions_from.empty() && !settings_.self.empty() &&
      m.actions_from != settings_.self) {
    // Two trainers answer this simulator and the other one's actions were applied: learning
    // from the step would pair it with actions this learner never sent.
    report_.verdict = Verdict::kRefusedOtherTrainer;
    ++s.health.refused_other_trainer;
    s.health.driven_by = m.actions_from;
    throttled(LogLevel::kError, "other " + s.name,
              "refused step " + std::to_string(m.step) + " of " + s.name +
                  ": the simulator applied the actions of " + m.actions_from +
                  ", not this trainer's (two trainers answer it; give it its `trainer` "
                  "parameter): not learned from, " +
                  std::to_string(s.health.refused_other_trainer) + " refused so far");
    return report_;
  }
  if (run_->finished()) {
    report_.verdict = Verdict::kIgnored;
    if (settings_.end_simulators) {
      report_.verdict = Verdict::kEnded;
      answer(s, m.session, m.step, nullptr, true);
    }
    return report_;
  }
  const StreamMessage kind = s.stream.classify(m.publisher, m.session, m.step, m.is_reset);
  if (kind == StreamMessage::kAnswered) {
    // A republished step. Sent again only when it is a copy of the step answered last that
    // came after the answer went out: that answer was lost on the way. Copies published
    // before the answer reached the simulator (during a long step), and older steps, are late.
    report_.verdict = Verdict::kIgnored;
    if (s.stream.resend_wanted(m.session, m.step, received) && !s.last_actions.empty()) {
      ++s.health.resent;
      report_.verdict = Verdict::kResent;
      answer(s, m.session, m.step, s.last_actions.data(), false);
      s.stream.answered(m.session, m.step, steady_ns());
      throttled(LogLevel::kWarn, "resent " + s.name,
                s.name + " republished step " + std::to_string(m.step) +
                    ", already answered: its actions were lost, sent again (" +
                    std::to_string(s.health.resent) + " times so far)");
    }
    return report_;
  }
  core::EnvStepView view;
  view.observations = m.observations.data;
  if (starts_stream(kind)) {
    if (kind == StreamMessage::kNewSession) {
      log_(LogLevel::kWarn, name + ": the simulator " + s.name + " restarted (session " +
                                hex(m.session) + "); episodes in progress are cut");
    } else if (kind == StreamMessage::kGap) {
      log_(LogLevel::kWarn, name + ": steps " + std::to_string(s.stream.last_step() + 1) + " to " +
                                std::to_string(m.step - 1) + " of " + s.name +
                                " were not received; episodes in progress are cut");
    }
    view.is_reset = true;
  } else {
    const std::size_t terms = s.info.reward_term_names.size();
    const std::size_t parameters = s.info.parameter_names.size();
    if (m.rewards.size != n || m.terminated.size != n || m.truncated.size != n ||
        m.final_observations.size != n * d || m.reward_terms.size != n * terms ||
        m.episode_parameters.size != n * parameters) {
      log_(LogLevel::kError, name + ": malformed observation message at step " +
                                 std::to_string(m.step) + "; restarting the stream");
      view.is_reset = true;
    } else {
      view.rewards = m.rewards.data;
      view.terminated = m.terminated.data;
      view.truncated = m.truncated.data;
      view.final_observations = m.final_observations.data;
      view.reward_terms = terms ? m.reward_terms.data : nullptr;
      view.episode_parameters = parameters ? m.episode_parameters.data : nullptr;
      view.num_episode_parameters = static_cast<int>(parameters);
    }
  }
  if (s.dropped) {
    if (!view.is_reset) return report_;  // cannot happen: a dropped stream was lost
    s.dropped = false;
    log_(LogLevel::kWarn, name + ": the simulator " + s.name + " is back (session " +
                              hex(m.session) + "): taken back as a new session");
  }
  SimulatorHealth& health = s.health;
  if (s.actions_sent_ns >= 0) health.wait_seconds += seconds(s.actions_sent_ns, received);
  s.actions_sent_ns = -1;
  const long env_steps_before = run_->agent().env_steps();
  const core::StepOutcome* out = nullptr;
  try {
    out = &run_->step(s.block, view);
  } catch (const std::exception& e) {
    // Nothing was stored. The stream cannot go on from a bad state: ask for fresh episodes.
    log_(LogLevel::kError, name + ": step " + std::to_string(m.step) + " of " + s.name +
                               " refused: " + e.what() + "; resetting the simulator");
    run_health_.error = "step " + std::to_string(m.step) + " of " + s.name + " refused (" +
                        e.what() + "); waiting for the simulator's reset";
    s.stream.lose();
    report_.verdict = Verdict::kRefusedStep;
    report_.request_reset = true;
    return report_;
  }
  run_health_.error.clear();
  // This simulator's part of the rollout: the samples its steps added.
  const long added = run_->agent().env_steps() - env_steps_before;
  health.rollout_samples += added;
  for (Simulator& other : sims_) other.health.rollout_total += added;
  if (out->update) {
    for (Simulator& other : sims_) {
      SimulatorHealth& h = other.health;
      h.last_rollout_samples = h.rollout_samples;
      h.last_rollout_total = h.rollout_total;
      h.rollout_samples = h.rollout_total = 0;
    }
  }
  report_.episodes = out->episodes;
  report_.num_episodes = out->num_episodes;
  report_.update = out->update;
  report_.steps_per_second = out->steps_per_second;
  report_.update_seconds = out->update_seconds;
  report_.times = run_->times();
  if (m.delivering_thread && (out->update || out->evaluation_due || out->actions == nullptr)) {
    ++health.long_steps_in_network_thread;
  }
  deliver_evaluations();  // background ones that ended, or were waited for by the update
  if (out->evaluation_due) evaluate(out->epoch);
  health.in_session = true;
  health.session = m.session;
  health.driven_by.clear();
  report_.verdict = Verdict::kAnswered;
  const std::int64_t now = steady_ns();
  if (out->actions != nullptr) {
    ++health.answered;
    s.actions_sent_ns = now;
    // [act_dim x N] column-major is the row-major [N x act_dim] the message carries. Copied:
    // with blocks, another simulator's step reuses the learner's storage.
    const core::Matrix& a = *out->actions;
    s.last_actions.assign(a.data(), a.data() + a.size());
    answer(s, m.session, m.step, s.last_actions.data(), false);
  }
  s.stream.answered(m.session, m.step, now);
  if (out->actions == nullptr && !report_.evaluation_interrupted) {
    finish();
    if (settings_.end_simulators) {
      report_.verdict = Verdict::kEnded;
      answer(s, m.session, m.step, nullptr, true);
    }
  }
  return report_;
}

void StreamDriver::evaluate(long epoch) {
  // The one before first: its recording is in recording_next_ until it is reported.
  run_->wait_for_evaluation();
  deliver_evaluations();
  evaluation::StepObserver observer;
  if (settings_.record_episodes && epoch % settings_.record_every == 0) {
    recording_next_ = std::make_shared<EpisodeRecording>();
    recording_epoch_ = epoch;
    observer = [buffer = recording_next_](int t, const envs::Task& task, const double* obs,
                                          const double* action, double reward, bool terminated,
                                          bool truncated) {
      buffer->add(t, task, obs, action, reward, terminated, truncated);
    };
  }
  run_->start_evaluation(epoch, std::move(observer), settings_.should_stop);
  deliver_evaluations();
}

void StreamDriver::deliver_evaluations() {
  const std::string& name = run_->settings().log_name;
  while (std::optional<FinishedEvaluation> e = run_->take_evaluation()) {
    std::shared_ptr<EpisodeRecording> recording;
    if (recording_next_ && recording_epoch_ == e->epoch) recording = std::move(recording_next_);
    if (e->interrupted) {
      report_.evaluation_interrupted = true;
      log_(LogLevel::kWarn, name + ": the evaluation of epoch " + std::to_string(e->epoch) +
                                " was " + e->error + "; the resumed run runs it first");
      continue;
    }
    if (!e->error.empty()) {
      log_(LogLevel::kError,
           name + ": evaluation of epoch " + std::to_string(e->epoch) + " failed: " + e->error);
      continue;
    }
    run_health_.has_test_return = true;
    run_health_.test_epoch = e->epoch;
    run_health_.test_return = e->result.mean_return;
    EvaluationReport r;
    r.epoch = e->epoch;
    r.env_steps = e->env_steps;
    r.gradient_steps = e->gradient_steps;
    r.result = std::move(e->result);
    if (recording) {
      recording->task = run_->settings().task;  // the simulator's name of it: a task file's path
      r.recording = std::move(recording);
    }
    report_.evaluations.push_back(std::move(r));
  }
}

void StreamDriver::finish() {
  report_.final_checkpoint = run_->finish();  // logs the totals, after the last evaluation
  deliver_evaluations();
  if (!report_.final_checkpoint) run_health_.error = "the final checkpoint could not be written";
  report_.run_over = true;
}

void StreamDriver::check_timeouts(std::int64_t now) {
  if (run_->finished()) return;
  const std::string& name = run_->settings().log_name;
  for (Simulator& s : sims_) {
    if (!s.known) continue;
    // With blocks, a simulator that leaves its actions unanswered is dropped from the
    // rollout, so that its pending actions do not hold the others' samples back.
    const std::int64_t heard = std::max(s.actions_sent_ns, s.last_obs_ns);
    if (settings_.blocks && !s.dropped && s.actions_sent_ns >= 0 &&
        seconds(heard, now) > settings_.sim_timeout) {
      run_->trainer().drop_block(s.block);
      s.dropped = true;
      s.actions_sent_ns = -1;
      s.health.in_session = false;
      s.stream.lose();
      log_(LogLevel::kWarn,
           name + ": the simulator " + s.name + " left its actions unanswered for " +
               with_decimals(settings_.sim_timeout, 1) +
               " s (sim_timeout): dropped from the rollout, its episodes in progress cut; it is "
               "taken back as a new session when it publishes again");
    }
    if (s.stalled) continue;
    if (seconds(s.last_obs_ns, now) > settings_.stall_warning) {
      s.stalled = true;
      log_(LogLevel::kWarn, name + ": no observation from " + s.name + " for " +
                                with_decimals(settings_.stall_warning, 0) +
                                " s; waiting for the simulator (collected data are kept)");
    }
  }
}

bool StreamDriver::next_step_is_long(int sim) const {
  const Simulator& s = at(sim);
  return s.known && run_->next_step_is_long(s.block);
}

void StreamDriver::count_deferred(int sim) {
  ++at(sim).health.deferred;
}

SimulatorHealth StreamDriver::simulator_health(int sim, std::int64_t now) const {
  const Simulator& s = at(sim);
  SimulatorHealth h = s.health;
  h.node = s.stream.publisher();
  h.seconds_since_observation = seconds(s.last_obs_ns, now);
  h.stall_seconds = settings_.stall_warning;
  h.finished = run_->finished();
  h.blocks = settings_.blocks;
  h.joined = s.known;
  h.dropped = s.dropped;
  if (s.dropped || !s.known) h.in_session = false;
  return h;
}

TrainerHealth StreamDriver::health(std::int64_t now) {
  TrainerHealth h = run_health_;
  const core::PpoAgent& agent = run_->agent();
  h.task = run_->settings().task;
  h.method = core::to_string(agent.config().method);
  h.env_steps = agent.env_steps();
  h.period_env_steps = h.env_steps - reported_env_steps_;
  h.period_seconds = seconds(reported_at_ns_, now);
  h.times = run_->times();
  h.budget_used = agent.budget_used();
  h.budget_total = agent.config().total_steps;
  h.budget_unit = budget_unit_name(agent.config());
  const double running = seconds(started_at_ns_, now);
  h.budget_per_second =
      running > 0.0 ? static_cast<double>(h.budget_used - started_budget_) / running : 0.0;
  h.finished = run_->finished();
  reported_env_steps_ = h.env_steps;
  reported_at_ns_ = now;
  return h;
}

std::uint64_t StreamDriver::refused_foreign() const {
  std::uint64_t n = 0;
  for (const Simulator& s : sims_) n += s.stream.refused_foreign();
  return n;
}

std::uint64_t StreamDriver::refused_other_trainer() const {
  std::uint64_t n = 0;
  for (const Simulator& s : sims_) n += s.health.refused_other_trainer;
  return n;
}

}  // namespace ppos::training
