#include "ppos/ros/trainer_node.hpp"

#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numeric>
#include <stdexcept>
#include <thread>

#include "ppos/EnvState.h"
#include "ppos/Episode.h"
#include "ppos/Reset.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ppos/ros/body_transforms.hpp"
#include "ppos/ros/diagnostic_conversion.hpp"
#include "ppos/ros/get_action_service.hpp"
#include "ppos/ros/message_conversion.hpp"
#include "ppos/ros/parameters.hpp"
#include "ppos/ros/robot_markers.hpp"
#include "ppos/training/alpha_setting.hpp"
#include "ppos/training/checkpoint_path.hpp"
#include "ppos/training/resume.hpp"

namespace ppos::nodes {

namespace {

/// The run's log lines as ROS log messages.
void ros_log(training::LogLevel level, const std::string& line) {
  switch (level) {
    case training::LogLevel::kInfo:
      ROS_INFO("%s", line.c_str());
      break;
    case training::LogLevel::kWarn:
      ROS_WARN("%s", line.c_str());
      break;
    case training::LogLevel::kError:
      ROS_ERROR("%s", line.c_str());
      break;
  }
}

}  // namespace

TrainerNode::TrainerNode(ros::NodeHandle nh, ros::NodeHandle pnh, LockstepThread lockstep_thread)
    : nh_(nh), pnh_(pnh), updater_(nh, pnh, pnh.getNamespace()) {
  // Services get their own queue and thread so that get_action answers during updates.
  service_nh_ = pnh_;
  service_nh_.setCallbackQueue(&service_queue_);

  // Every parameter is checked before waiting for the simulator, so that a mistake stops the
  // launch at once: a misspelled key would otherwise be ignored.
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  check_known_parameters(pnh_.getNamespace(), names, known_parameters());
  training::RunSettings settings;
  settings.checkpoint_every = read_at_least("checkpoint_every", 10, 0);
  settings.schedule.epochs = read_at_least("epochs", 100, 0);
  settings.schedule.steps_per_epoch = read_at_least("steps_per_epoch", 0, 0);
  settings.test_episodes = read_at_least("test_episodes", 0, 0);
  settings.test_threads = read_at_least("test_threads", 2, 1);
  settings.update_threads = read_at_least(
      "num_threads", static_cast<int>(std::max(1u, std::thread::hardware_concurrency())), 1);
  settings.model_dir = pnh_.param<std::string>("model_dir", "");
  record_every_ = read_at_least("record_every", 10, 1);
  shutdown_when_done_ = pnh_.param("shutdown_when_done", true);
  stall_warning_ = pnh_.param("stall_warning", 5.0);
  if (!(stall_warning_ > 0.0)) {
    throw std::invalid_argument("parameter '" + pnh_.resolveName("stall_warning") +
                                "' must be > 0, got " + std::to_string(stall_warning_));
  }
  const bool resume = pnh_.param("resume", false);
  // The whole run's model goes to the checkpoint: a path that cannot be written fails now, not
  // at the end. This also creates its directory (by default ~/.ros, which may not exist yet).
  if (pnh_.getParam("checkpoint", checkpoint_path_)) {
    check_writable_file(checkpoint_path_, "parameter '" + pnh_.resolveName("checkpoint") + "'");
  }

  const std::string sim = pnh_.param<std::string>("sim", "ppos_sim");
  const std::string info_name = nh_.resolveName(sim + "/env_info");
  sim_reset_service_ = nh_.resolveName(sim + "/reset");
  ROS_INFO("ppos_trainer: waiting for the simulator (%s)", info_name.c_str());
  EnvInfo info;
  while (ros::ok()) {
    if (ros::service::waitForService(info_name, ros::Duration(5.0)) &&
        ros::service::call(info_name, info) && info.response.success) {
      break;
    }
    ROS_WARN("ppos_trainer: still waiting for %s", info_name.c_str());
  }
  if (!ros::ok()) throw std::runtime_error("shut down while waiting for " + info_name);
  env_ = info.response;
  // Observations are taken from the simulator's node only, by caller id (a simulator too old
  // to name itself leaves it empty: then from any publisher).
  stream_.set_publisher(env_.node);

  const core::PpoConfig config = load_config(env_);
  if (!pnh_.hasParam("checkpoint")) {
    checkpoint_path_ =
        training::default_checkpoint_path(env_.task, core::to_string(config.method), config.seed);
    check_writable_file(checkpoint_path_, "the default checkpoint");
  }
  settings.task = env_.task;
  settings.reward_term_names = env_.reward_term_names;
  settings.checkpoint_path = checkpoint_path_;
  const training::LogSink log = ros_log;
  if (resume) {
    // The PpoConfig fields given as parameters: on resume, each must match the checkpoint.
    std::map<std::string, std::string> given;
    for (const std::string& key : core::PpoConfig::keys()) {
      XmlRpc::XmlRpcValue value;
      if (pnh_.getParam(key, value)) given[key] = param_to_text(value);
    }
    training::ResumedAgent resumed = training::resume_agent(
        checkpoint_path_, env_.task, static_cast<int>(env_.obs_dim), static_cast<int>(env_.act_dim),
        static_cast<int>(env_.num_envs), given, log,
        "ppos_trainer");  // throws, naming the checkpoint
    alpha_setting_ = resumed.alpha_setting;
    settings.alpha_setting = alpha_setting_;
    run_ = std::make_unique<training::TrainingRun>(settings, std::move(resumed.agent), log);
  } else {
    const Eigen::Map<const core::Vector> low(env_.action_low.data(), env_.act_dim);
    const Eigen::Map<const core::Vector> high(env_.action_high.data(), env_.act_dim);
    settings.alpha_setting = alpha_setting_;
    run_ = std::make_unique<training::TrainingRun>(
        settings,
        core::PpoAgent(config, static_cast<int>(env_.obs_dim), static_cast<int>(env_.act_dim), low,
                       high),
        log);
  }

  action_pub_ = nh_.advertise<EnvAction>("actions", 4);
  episode_pub_ = pnh_.advertise<Episode>("episodes", 100);
  update_pub_ = pnh_.advertise<UpdateStats>("updates", 100);
  run_info_pub_ = pnh_.advertise<RunInfo>("run_info", 1, /*latch=*/true);
  evaluation_pub_ = pnh_.advertise<Evaluation>("evaluations", 100);
  run_info_pub_.publish(run_info_message(*run_, ros::Time::now()));

  const std::string episode_bag = pnh_.param<std::string>("episode_bag", "");
  const evaluation::PolicyEvaluator* evaluator = run_->evaluator();
  if (!episode_bag.empty() && evaluator) {
    episode_bag_ =
        std::make_unique<rosbag::Bag>(episode_bag, rosbag::bagmode::Write);  // throws naming it
    bag_time_ = ros::Time(1.0);
    eval_frames_ = body_frame_names(evaluator->pool().task(0).model(), "eval/");
    // The test environment's geometry once per bag, latched on replay (rosbag play), for RViz.
    // A given connection header replaces rosbag's own, so it carries the type fields too.
    using Markers = visualization_msgs::MarkerArray;
    const auto latched = boost::make_shared<ros::M_string>(
        ros::M_string{{"latching", "1"},
                      {"callerid", ros::this_node::getName()},
                      {"topic", "/ppos_eval/robot_markers"},
                      {"type", ros::message_traits::datatype<Markers>()},
                      {"md5sum", ros::message_traits::md5sum<Markers>()},
                      {"message_definition", ros::message_traits::definition<Markers>()}});
    episode_bag_->write(
        "/ppos_eval/robot_markers", bag_time_,
        robot_markers(evaluator->pool().task(0).model(), eval_frames_, "world", "eval"), latched);
    ROS_INFO("ppos_trainer: recording test episodes to %s", episode_bag.c_str());
  }

  get_action_srv_ = service_nh_.advertiseService("get_action", &TrainerNode::on_get_action, this);
  save_srv_ =
      service_nh_.advertiseService("save_checkpoint", &TrainerNode::on_save_checkpoint, this);
  info_srv_ = service_nh_.advertiseService("env_info", &TrainerNode::on_env_info, this);
  service_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &service_queue_);
  service_spinner_->start();

  last_obs_ns_ = static_cast<std::int64_t>(ros::SteadyTime::now().toNSec());
  long_step_next_ = run_->next_step_is_long();
  ros::SubscribeOptions observations;
  // The whole event: its publisher's caller id is checked against the simulator's.
  observations.initByFullCallbackType<const ros::MessageEvent<const EnvObservation>&>(
      "observations", 16,
      [this](const ros::MessageEvent<const EnvObservation>& event) { on_observation(event); });
  observations.transport_hints = ros::TransportHints().tcpNoDelay();
  if (lockstep_thread == LockstepThread::kDelivering) {
    obs_queue_ = std::make_unique<ImmediateCallbackQueue>(
        nh_.getCallbackQueue(), [this] { return long_step_next_.load(std::memory_order_acquire); });
    observations.callback_queue = obs_queue_.get();
  }
  obs_sub_ = nh_.subscribe(observations);
  apply_lockstep_cpu(pnh_, obs_queue_.get());

  watchdog_ = nh_.createSteadyTimer(ros::WallDuration(1.0), &TrainerNode::on_watchdog, this);
  simulator_.ns = nh_.resolveName(sim);
  start_diagnostics();
  ROS_INFO("%s", run_->describe().c_str());
  if (run_->finished()) finish();
}

TrainerNode::~TrainerNode() {
  diagnostic_timer_.stop();
  // Waits for an observation callback in progress in a delivering thread; none starts after.
  obs_sub_.shutdown();
  nh_.getCallbackQueue()->removeByID(reinterpret_cast<std::uint64_t>(this));  // DeferredCalls
  if (service_spinner_) service_spinner_->stop();
  // Shutdown checkpoint (a finished run has written its final one already).
  if (run_ && !run_->finished() && !checkpoint_path_.empty()) run_->save(checkpoint_path_);
}

std::set<std::string> TrainerNode::known_parameters() {
  const std::vector<std::string> fields = core::PpoConfig::keys();
  std::set<std::string> known(fields.begin(), fields.end());
  // The node's own parameters (see the class comment), and the per-task alphas of the configs.
  for (const char* key : {"sim", "alpha_ppos", "alpha_pporb", "checkpoint", "checkpoint_every",
                          "resume", "shutdown_when_done", "stall_warning", "lockstep_cpu", "epochs",
                          "test_episodes", "test_threads", "num_threads", "model_dir",
                          "episode_bag", "record_every", "steps_per_epoch", "diagnostic_period"}) {
    known.insert(key);
  }
  return known;
}

int TrainerNode::read_at_least(const std::string& key, int fallback, int minimum) const {
  const int value = pnh_.param(key, fallback);
  if (value < minimum) {
    throw std::invalid_argument("parameter '" + pnh_.resolveName(key) + "' must be >= " +
                                std::to_string(minimum) + ", got " + std::to_string(value));
  }
  return value;
}

core::PpoConfig TrainerNode::load_config(const EnvInfo::Response& info) {
  core::PpoConfig config = read_ppo_config(pnh_, core::PpoConfig{}, {"alpha"});
  XmlRpc::XmlRpcValue alpha_value;  // a string ("auto", "default") or a number
  alpha_setting_ = pnh_.getParam("alpha", alpha_value) ? param_to_text(alpha_value) : "default";
  const auto task_alpha = [&](const std::string& key) {
    XmlRpc::XmlRpcValue v;
    return pnh_.getParam(key, v) ? param_to_text(v) : std::string();
  };
  training::apply_alpha_setting(config, alpha_setting_, task_alpha("alpha_ppos"),
                                task_alpha("alpha_pporb"), static_cast<int>(info.obs_dim),
                                "parameter '" + pnh_.resolveName("alpha") + "'");
  config.num_envs = static_cast<int>(info.num_envs);
  config.validate();
  return config;
}

void TrainerNode::on_observation(const ros::MessageEvent<const EnvObservation>& event) {
  const EnvObservation& msg = *event.getConstMessage();
  const StreamMessage kind =
      stream_.classify(event.getPublisherName(), msg.session, msg.step, msg.is_reset);
  if (kind == StreamMessage::kForeign) {
    // Anyone can publish on the topic: forged steps would be learned from, and their
    // episodes published as the simulator's.
    ROS_WARN_THROTTLE(5.0,
                      "ppos_trainer: refused an observation published by %s (session %llx step "
                      "%llu): the simulator is %s; %llu refused so far",
                      event.getPublisherName().c_str(),
                      static_cast<unsigned long long>(msg.session),
                      static_cast<unsigned long long>(msg.step), stream_.publisher().c_str(),
                      static_cast<unsigned long long>(stream_.refused_foreign()));
    return;
  }
  last_obs_ns_.store(static_cast<std::int64_t>(ros::SteadyTime::now().toNSec()),
                     std::memory_order_relaxed);
  if (stalled_.exchange(false)) ROS_INFO("ppos_trainer: the simulator answers again");
  if (run_->finished()) return;
  const std::size_t n = env_.num_envs, d = env_.obs_dim;
  if (msg.task != env_.task || msg.num_envs != env_.num_envs || msg.obs_dim != env_.obs_dim ||
      msg.observations.size() != n * d) {
    ROS_ERROR_THROTTLE(5.0,
                       "ppos_trainer: ignoring an observation of %s x %u (obs %u, %zu values); "
                       "training %s x %zu (obs %zu)",
                       msg.task.c_str(), msg.num_envs, msg.obs_dim, msg.observations.size(),
                       env_.task.c_str(), n, d);
    return;
  }
  if (kind == StreamMessage::kAnswered) return;  // a republished step already answered
  core::EnvStepView view;
  view.observations = msg.observations.data();
  if (starts_stream(kind)) {
    if (kind == StreamMessage::kNewSession) {
      ROS_WARN("ppos_trainer: the simulator restarted (session %llx); episodes in progress are cut",
               static_cast<unsigned long long>(msg.session));
    } else if (kind == StreamMessage::kGap) {
      ROS_WARN("ppos_trainer: steps %llu to %llu were not received; episodes in progress are cut",
               static_cast<unsigned long long>(stream_.last_step() + 1),
               static_cast<unsigned long long>(msg.step - 1));
    }
    view.is_reset = true;
  } else {
    const std::size_t terms = env_.reward_term_names.size();
    if (msg.rewards.size() != n || msg.terminated.size() != n || msg.truncated.size() != n ||
        msg.final_observations.size() != n * d || msg.reward_terms.size() != n * terms) {
      ROS_ERROR("ppos_trainer: malformed observation message at step %llu; restarting the stream",
                static_cast<unsigned long long>(msg.step));
      view.is_reset = true;
    } else {
      view.rewards = msg.rewards.data();
      view.terminated = msg.terminated.data();
      view.truncated = msg.truncated.data();
      view.final_observations = msg.final_observations.data();
      view.reward_terms = terms ? msg.reward_terms.data() : nullptr;
    }
  }
  const core::Matrix* actions = nullptr;
  std::unique_lock<std::mutex> lock(agent_mutex_);
  const core::StepOutcome* outcome = nullptr;
  const std::int64_t received_ns = last_obs_ns_.load(std::memory_order_relaxed);
  if (actions_sent_ns_ >= 0) simulator_.wait_seconds += 1e-9 * (received_ns - actions_sent_ns_);
  actions_sent_ns_ = -1;
  const long env_steps_before = run_->agent().env_steps();
  try {
    outcome = &run_->step(view);
  } catch (const std::exception& e) {
    // Nothing was stored. The stream cannot go on from a bad state: ask for fresh episodes.
    ROS_ERROR("ppos_trainer: step %llu refused: %s; resetting the simulator",
              static_cast<unsigned long long>(msg.step), e.what());
    run_health_.error = "step " + std::to_string(msg.step) + " refused (" + e.what() +
                        "); waiting for the simulator's reset";
    stream_.lose();
    lock.unlock();
    request_sim_reset();
    return;
  }
  run_health_.error.clear();
  // This simulator's part of the rollout (one simulator: all of it).
  simulator_.rollout_samples += run_->agent().env_steps() - env_steps_before;
  simulator_.rollout_total = simulator_.rollout_samples;
  if (outcome->update) {
    simulator_.last_rollout_samples = simulator_.rollout_samples;
    simulator_.last_rollout_total = simulator_.rollout_total;
    simulator_.rollout_samples = simulator_.rollout_total = 0;
  }
  const ros::Time now = ros::Time::now();
  for (const core::EpisodeSummary& e : *outcome)
    episode_pub_.publish(to_message(e, env_.reward_term_names, now));
  if (outcome->update) {
    update_pub_.publish(to_message(*outcome->update, outcome->steps_per_second,
                                   outcome->update_seconds, run_->times(), now));
  }
  if (outcome->evaluation_due) evaluate(outcome->epoch);
  actions = outcome->actions;  // the learner's, unchanged until its next step
  long_step_next_.store(run_->next_step_is_long(), std::memory_order_release);
  simulator_.in_session = true;
  simulator_.session = msg.session;
  if (actions != nullptr) {
    ++simulator_.answered;
    actions_sent_ns_ = static_cast<std::int64_t>(ros::SteadyTime::now().toNSec());
  }
  lock.unlock();
  stream_.answered(msg.session, msg.step);
  if (actions == nullptr) {
    finish();
    return;
  }
  EnvAction::Ptr out(new EnvAction);
  out->header.stamp = msg.header.stamp;
  out->session = msg.session;
  out->step = msg.step;
  out->num_envs = env_.num_envs;
  out->act_dim = env_.act_dim;
  // [act_dim x N] column-major is the row-major [N x act_dim] the message carries.
  out->actions.assign(actions->data(), actions->data() + actions->size());
  action_pub_.publish(EnvAction::ConstPtr(out));
}

void TrainerNode::request_sim_reset() {
  nh_.getCallbackQueue()->addCallback(
      boost::make_shared<DeferredCall>([this] {
        Reset reset;
        reset.request.seed = -1;
        if (!ros::service::call(sim_reset_service_, reset)) {
          ROS_ERROR("ppos_trainer: the simulator's reset service did not answer");
        }
      }),
      reinterpret_cast<std::uint64_t>(this));
}

void TrainerNode::evaluate(long epoch) {
  const bool record = episode_bag_ && epoch % record_every_ == 0;
  evaluation::EvaluationResult r;
  try {
    r = run_->evaluate(
        epoch,
        record ? evaluation::StepObserver([this](int t, const envs::Task& task, const double* obs,
                                                 const double* action, double reward,
                                                 bool terminated, bool truncated) {
          record_step(t, task, obs, action, reward, terminated, truncated);
        })
               : evaluation::StepObserver());
  } catch (const std::exception& e) {
    ROS_ERROR("ppos_trainer: evaluation of epoch %ld failed: %s", epoch, e.what());
    return;
  }
  run_health_.has_test_return = true;
  run_health_.test_epoch = epoch;
  run_health_.test_return = r.mean_return;
  const core::PpoAgent& agent = run_->agent();
  evaluation_pub_.publish(
      to_message(r, epoch, agent.env_steps(), agent.gradient_steps(), ros::Time::now()));
}

void TrainerNode::record_step(int t, const envs::Task& task, const double* obs,
                              const double* action, double reward, bool terminated,
                              bool truncated) {
  const bool done = terminated || truncated;
  const ros::Time stamp = bag_time_ + ros::Duration(t * task.dt());
  EnvObservation o;
  o.header.stamp = stamp;
  o.header.frame_id = "world";
  o.step = static_cast<std::uint64_t>(t);
  o.is_reset = t == 0;
  o.task = task.name();
  o.num_envs = 1;
  o.obs_dim = static_cast<std::uint32_t>(task.obs_dim());
  o.observations.assign(obs, obs + task.obs_dim());
  o.rewards = {reward};
  o.terminated = {static_cast<std::uint8_t>(terminated)};
  o.truncated = {static_cast<std::uint8_t>(truncated)};
  episode_bag_->write("/ppos_eval/observations", stamp, o);
  if (action != nullptr) {
    EnvAction a;
    a.header.stamp = stamp;
    a.step = static_cast<std::uint64_t>(t - 1);
    a.num_envs = 1;
    a.act_dim = static_cast<std::uint32_t>(task.act_dim());
    a.actions.assign(action, action + task.act_dim());
    episode_bag_->write("/ppos_eval/actions", stamp, a);
  }
  if (!done) {
    // Body poses of the state reached (on the last step the pool has reset the env already).
    tf2_msgs::TFMessage tf;
    append_body_transforms(task.model(), task.data(), eval_frames_, "world", stamp, tf.transforms);
    episode_bag_->write("/tf", stamp, tf);
    // The full state reached, for an exact replay (ppos_render).
    EnvState state;
    state.header.stamp = stamp;
    state.step = static_cast<std::uint64_t>(t);
    state.task = task.name();
    state.qpos.assign(task.data()->qpos, task.data()->qpos + task.model()->nq);
    state.qvel.assign(task.data()->qvel, task.data()->qvel + task.model()->nv);
    episode_bag_->write("/ppos_eval/state", stamp, state);
  } else {
    bag_time_ = stamp + ros::Duration(1.0);  // a pause between recorded episodes
  }
}

void TrainerNode::finish() {
  if (!run_->finish()) {  // logs the totals and writes the final checkpoint
    std::lock_guard<std::mutex> lock(agent_mutex_);
    run_health_.error = "the final checkpoint could not be written";
  }
  if (episode_bag_) {
    ROS_INFO("ppos_trainer: test episodes recorded in %s", episode_bag_->getFileName().c_str());
    episode_bag_->close();  // complete and indexed: rosbag play can read it now
    episode_bag_.reset();
  }
  if (shutdown_when_done_) {
    // roslaunch announces the end of a required node as "REQUIRED process [...] has died!":
    // say first that this one is the normal end.
    ROS_INFO(
        "ppos_trainer: the budget of %ld steps is spent: the trainer ends, and the launch with it, "
        "on purpose (roslaunch reports that as \"REQUIRED process [...] has died!\": this is "
        "the normal end)",
        run_->agent().config().total_steps);
    ros::requestShutdown();
  }
}

bool TrainerNode::on_save_checkpoint(SaveCheckpoint::Request& req, SaveCheckpoint::Response& res) {
  // This runs on the service thread: wait until the learner is between steps.
  std::lock_guard<std::mutex> lock(agent_mutex_);
  res.path = req.path.empty() ? checkpoint_path_ : req.path;
  res.success = run_->save(res.path, &res.message);
  return true;
}

bool TrainerNode::on_get_action(GetAction::Request& req, GetAction::Response& res) {
  const auto snapshot = run_->trainer().policy_snapshot();
  if (snapshot != served_source_) {
    served_ = *snapshot;
    served_source_ = snapshot;
  }
  return answer_get_action(served_, req, res, "ppos_trainer");
}

bool TrainerNode::on_env_info(EnvInfo::Request&, EnvInfo::Response& res) {
  res = env_;
  res.mode = "trainer";
  res.node = ros::this_node::getName();
  res.peer = stream_.publisher();
  res.refused_foreign = stream_.refused_foreign();
  res.refused_stale = 0;  // the simulator's counts when the trainer started: not the trainer's
  res.refused_invalid = 0;
  res.success = true;
  return true;
}

void TrainerNode::start_diagnostics() {
  // Statuses every ~diagnostic_period seconds of wall clock, forced from a steady timer: the
  // updater's own schedule reads ros::Time, which is the simulator's /clock under
  // /use_sim_time. One status per simulator (named after its namespace), one for the run.
  updater_.setHardwareID(core::to_string(run_->agent().config().method) + " on " + env_.task);
  updater_.add(
      "simulator " + simulator_.ns, [this](diagnostic_updater::DiagnosticStatusWrapper& status) {
        std::lock_guard<std::mutex> lock(agent_mutex_);
        SimulatorHealth h = simulator_;
        h.node = stream_.publisher();
        h.seconds_since_observation =
            1e-9 * static_cast<double>(static_cast<std::int64_t>(ros::SteadyTime::now().toNSec()) -
                                       last_obs_ns_.load(std::memory_order_relaxed));
        h.stall_seconds = stall_warning_;
        h.finished = run_->finished();
        fill_status(h, status);
      });
  updater_.add("training", [this](diagnostic_updater::DiagnosticStatusWrapper& status) {
    std::lock_guard<std::mutex> lock(agent_mutex_);
    fill_status(health(), status);
  });
  reported_env_steps_ = run_->agent().env_steps();
  started_budget_ = run_->agent().budget_used();
  reported_at_ = started_at_ = ros::SteadyTime::now();
  diagnostic_timer_ =
      nh_.createSteadyTimer(ros::WallDuration(updater_.getPeriod()),
                            [this](const ros::SteadyTimerEvent&) { updater_.force_update(); });
}

TrainerHealth TrainerNode::health() {
  TrainerHealth h = run_health_;
  const core::PpoAgent& agent = run_->agent();
  h.task = env_.task;
  h.method = core::to_string(agent.config().method);
  h.env_steps = agent.env_steps();
  h.period_env_steps = h.env_steps - reported_env_steps_;
  const ros::SteadyTime now = ros::SteadyTime::now();
  h.period_seconds = (now - reported_at_).toSec();
  h.times = run_->times();
  h.budget_used = agent.budget_used();
  h.budget_total = agent.config().total_steps;
  h.budget_unit = training::budget_unit_name(agent.config());
  const double running = (now - started_at_).toSec();
  h.budget_per_second =
      running > 0.0 ? static_cast<double>(h.budget_used - started_budget_) / running : 0.0;
  h.finished = run_->finished();
  reported_env_steps_ = h.env_steps;
  reported_at_ = now;
  return h;
}

void TrainerNode::on_watchdog(const ros::SteadyTimerEvent&) {
  {
    std::lock_guard<std::mutex> lock(agent_mutex_);
    if (run_->finished()) return;
  }
  if (stalled_) return;
  const std::int64_t now = static_cast<std::int64_t>(ros::SteadyTime::now().toNSec());
  if (1e-9 * static_cast<double>(now - last_obs_ns_.load(std::memory_order_relaxed)) >
      stall_warning_) {
    stalled_ = true;
    ROS_WARN(
        "ppos_trainer: no observation for %.0f s; waiting for the simulator (collected data are "
        "kept)",
        stall_warning_);
  }
}

}  // namespace ppos::nodes
