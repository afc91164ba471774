#include "ppos/ros/trainer_node.hpp"

#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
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

/// Wall-clock seconds between the last messages of a finished run and the node's shutdown.
constexpr double kShutdownGraceSeconds = 2.0;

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
  const std::string counting = pnh_.param<std::string>("epoch_counting", "run");
  if (counting != "run" && counting != "per_epoch") {
    throw std::invalid_argument("parameter '" + pnh_.resolveName("epoch_counting") +
                                "' must be run or per_epoch, got '" + counting + "'");
  }
  settings.schedule.per_epoch = counting == "per_epoch";
  settings.test_episodes = read_at_least("test_episodes", 0, 0);
  settings.test_threads = read_at_least("test_threads", 2, 1);
  settings.update_threads = read_at_least(
      "num_threads", static_cast<int>(std::max(1u, std::thread::hardware_concurrency())), 1);
  settings.model_dir = pnh_.param<std::string>("model_dir", "");
  // A task file's domain randomisation in the test environments too (default: nominal model).
  settings.randomise_tests = pnh_.param("randomise_tests", false);
  settings.test_policy =
      evaluation::parse_test_policy(pnh_.param<std::string>("test_policy", "deterministic"));
  const bool overwrite = pnh_.param("overwrite", false);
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

  sim_timeout_ = pnh_.param("sim_timeout", 5.0);
  if (!(sim_timeout_ > 0.0)) {
    throw std::invalid_argument("parameter '" + pnh_.resolveName("sim_timeout") +
                                "' must be > 0, got " + std::to_string(sim_timeout_));
  }
  lockstep_thread_ = lockstep_thread;
  std::vector<std::string> namespaces;
  if (pnh_.hasParam("sims")) {
    if (pnh_.hasParam("sim")) {
      throw std::invalid_argument("parameters '" + pnh_.resolveName("sim") + "' and '" +
                                  pnh_.resolveName("sims") + "' are both set: give one");
    }
    if (!pnh_.getParam("sims", namespaces) || namespaces.empty()) {
      throw std::invalid_argument("parameter '" + pnh_.resolveName("sims") +
                                  "' must be a non-empty list of simulator namespaces");
    }
  } else {
    namespaces.push_back(pnh_.param<std::string>("sim", "ppos_sim"));
  }
  blocks_ = namespaces.size() > 1;
  for (const std::string& ns : namespaces) {
    auto sim = std::make_unique<Simulator>();
    sim->ns = nh_.resolveName(ns);
    for (const auto& other : sims_) {
      if (other->ns == sim->ns) {
        throw std::invalid_argument("parameter '" + pnh_.resolveName("sims") + "' lists " +
                                    sim->ns + " twice");
      }
    }
    sim->info_service = nh_.resolveName(ns + "/env_info");
    sim->reset_service = nh_.resolveName(ns + "/reset");
    sim->health.ns = sim->ns;
    sims_.push_back(std::move(sim));
  }
  // Training starts with the first simulator that is up; with blocks, the others join later
  // (on_join_timer).
  ROS_INFO("ppos_trainer: waiting for the simulator (%s%s)", sims_[0]->info_service.c_str(),
           blocks_ ? " or another listed one" : "");
  Simulator* first = nullptr;
  while (ros::ok() && first == nullptr) {
    for (const auto& sim : sims_) {
      EnvInfo info;
      const double wait = blocks_ ? 1.0 : 5.0;
      if (ros::service::waitForService(sim->info_service, ros::Duration(wait)) &&
          ros::service::call(sim->info_service, info) && info.response.success) {
        sim->env = info.response;
        sim->known = true;
        first = sim.get();
        break;
      }
    }
    if (first == nullptr)
      ROS_WARN("ppos_trainer: still waiting for %s", sims_[0]->info_service.c_str());
  }
  if (!ros::ok()) throw std::runtime_error("shut down while waiting for " + sims_[0]->info_service);
  env_ = first->env;
  if (blocks_) {
    // The rollout's size: rollout_steps x num_envs samples, whichever simulators give them.
    int num_envs = static_cast<int>(sims_.size() * env_.num_envs);
    if (pnh_.hasParam("num_envs")) num_envs = read_at_least("num_envs", num_envs, 1);
    env_.num_envs = static_cast<std::uint32_t>(num_envs);
  }

  const core::PpoConfig config = load_config(env_);
  if (!pnh_.hasParam("checkpoint")) {
    checkpoint_path_ = training::default_checkpoint_path(env_.task, core::to_string(config.method),
                                                         config.seed, "default", alpha_setting_);
    check_writable_file(checkpoint_path_, "the default checkpoint");
  }
  if (!resume && !overwrite && std::filesystem::exists(checkpoint_path_)) {
    throw std::invalid_argument(
        "the checkpoint '" + checkpoint_path_ +
        "' exists (an earlier run's): resume:=true continues it, "
        "overwrite:=true replaces it, checkpoint:=FILE starts one elsewhere");
  }
  checkpoint_dir_ = pnh_.param<std::string>(
      "checkpoint_dir", std::filesystem::absolute(checkpoint_path_).parent_path().string());
  settings.progress_path =
      pnh_.param<std::string>("progress", training::progress_path_beside(checkpoint_path_));
  try {
    settings.task_options = envs::parse_task_options(env_.task_options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("the simulator's task_options: " + std::string(e.what()));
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
    // The rollout's width is the checkpoint's unless `num_envs` is given with blocks: a run
    // resumes with any number of simulators.
    const int width = blocks_ && pnh_.hasParam("num_envs") ? static_cast<int>(env_.num_envs) : 0;
    training::ResumedAgent resumed = training::resume_agent(
        checkpoint_path_, env_.task, static_cast<int>(env_.obs_dim), static_cast<int>(env_.act_dim),
        width, given, log, "ppos_trainer");  // throws, naming the checkpoint
    env_.num_envs = static_cast<std::uint32_t>(resumed.agent.num_envs());
    // One simulator of another width than the checkpoint's (written with several) is its block.
    if (env_.num_envs != first->env.num_envs) blocks_ = true;
    alpha_setting_ = resumed.alpha_setting;
    settings.alpha_setting = alpha_setting_;
    settings.resumed_metadata = resumed.metadata;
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

  // The evaluation that a stopped run left undone belongs to its epoch: it comes first.
  if (const long pending = run_->pending_evaluation(); pending > 0) evaluate(pending);
  for (const auto& sim : sims_) {
    sim->last_obs_ns = static_cast<std::int64_t>(ros::SteadyTime::now().toNSec());
  }
  connect(*first, lockstep_thread);
  if (blocks_) {
    on_join_timer(ros::SteadyTimerEvent());  // the others that are up already join now
    join_timer_ = nh_.createSteadyTimer(ros::WallDuration(1.0), &TrainerNode::on_join_timer, this);
  }

  watchdog_ = nh_.createSteadyTimer(ros::WallDuration(1.0), &TrainerNode::on_watchdog, this);
  start_diagnostics();
  ROS_INFO("%s", run_->describe().c_str());
  if (run_->finished()) finish();
}

TrainerNode::~TrainerNode() {
  diagnostic_timer_.stop();
  join_timer_.stop();
  // Waits for an observation callback in progress in a delivering thread; none starts after.
  for (const auto& sim : sims_) sim->sub.shutdown();
  nh_.getCallbackQueue()->removeByID(reinterpret_cast<std::uint64_t>(this));  // DeferredCalls
  if (service_spinner_) service_spinner_->stop();
  // Shutdown checkpoint (a finished run has written its final one already); the lock waits for
  // a save_checkpoint call in progress.
  std::lock_guard<std::mutex> lock(agent_mutex_);
  if (run_ && !run_->finished() && !checkpoint_path_.empty()) {
    std::string message;
    if (run_->save(checkpoint_path_, &message))
      ROS_INFO("ppos_trainer: shutting down: %s", message.c_str());
  }
}

std::set<std::string> TrainerNode::known_parameters() {
  const std::vector<std::string> fields = core::PpoConfig::keys();
  std::set<std::string> known(fields.begin(), fields.end());
  // The node's own parameters (see the class comment), and the per-task alphas of the configs.
  for (const char* key : {"sim",
                          "sims",
                          "sim_timeout",
                          "alpha_ppos",
                          "alpha_pporb",
                          "checkpoint",
                          "checkpoint_every",
                          "resume",
                          "shutdown_when_done",
                          "stall_warning",
                          "lockstep_cpu",
                          "epochs",
                          "test_episodes",
                          "test_threads",
                          "num_threads",
                          "model_dir",
                          "episode_bag",
                          "record_every",
                          "steps_per_epoch",
                          "diagnostic_period",
                          "test_policy",
                          "epoch_counting",
                          "overwrite",
                          "progress",
                          "checkpoint_dir",
                          "randomise_tests"}) {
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

void TrainerNode::check_same_task(const Simulator& sim) const {
  const EnvInfo::Response& e = sim.env;
  const auto mismatch = [&](const std::string& what) {
    return std::invalid_argument(
        "ppos_trainer: simulator " + sim.ns + " runs " + what + "; the trainer learns " +
        env_.task + " (obs " + std::to_string(env_.obs_dim) + ", act " +
        std::to_string(env_.act_dim) + ") of the first simulator: all of " +
        pnh_.resolveName("sims") + " must run the same task");
  };
  if (e.task != env_.task) throw mismatch("task " + e.task);
  if (e.obs_dim != env_.obs_dim || e.act_dim != env_.act_dim) {
    throw mismatch("obs " + std::to_string(e.obs_dim) + ", act " + std::to_string(e.act_dim));
  }
  if (e.action_low != env_.action_low || e.action_high != env_.action_high) {
    throw mismatch("other action bounds");
  }
  if (e.reward_term_names != env_.reward_term_names) throw mismatch("other reward terms");
}

void TrainerNode::connect(Simulator& sim, LockstepThread lockstep_thread) {
  if (blocks_) {
    std::lock_guard<std::mutex> lock(agent_mutex_);
    sim.block = run_->trainer().add_block(static_cast<int>(sim.env.num_envs));  // throws
    sim.last_obs_ns = static_cast<std::int64_t>(ros::SteadyTime::now().toNSec());
  }
  // Observations are taken from the simulator's node only, by caller id (a simulator too old
  // to name itself leaves it empty: then from any publisher).
  sim.stream.set_publisher(sim.env.node);
  sim.health.node = sim.env.node;
  const std::string obs_topic =
      sim.env.observations_topic.empty() ? "observations" : sim.env.observations_topic;
  const std::string act_topic = sim.env.actions_topic.empty() ? "actions" : sim.env.actions_topic;
  sim.action_pub = nh_.advertise<EnvAction>(act_topic, 4);
  Simulator* target = &sim;
  ros::SubscribeOptions observations;
  // The whole event: its publisher's caller id is checked against the simulator's.
  observations.initByFullCallbackType<const ros::MessageEvent<const EnvObservation>&>(
      obs_topic, 16, [this, target](const ros::MessageEvent<const EnvObservation>& event) {
        on_observation(*target, event);
      });
  observations.transport_hints = ros::TransportHints().tcpNoDelay();
  if (lockstep_thread == LockstepThread::kDelivering) {
    sim.queue = std::make_unique<ImmediateCallbackQueue>(nh_.getCallbackQueue(), [this, target] {
      return target->long_step_next.load(std::memory_order_acquire) ||
             long_step_running_.load(std::memory_order_acquire);
    });
    observations.callback_queue = sim.queue.get();
  }
  {
    std::lock_guard<std::mutex> lock(agent_mutex_);
    update_long_step_flags();
  }
  sim.sub = nh_.subscribe(observations);
  apply_lockstep_cpu(pnh_, sim.queue.get());
  if (blocks_) {
    ROS_INFO("ppos_trainer: simulator %s (%s, %u envs) joins as block %d; observations on %s",
             sim.ns.c_str(), sim.env.node.c_str(), sim.env.num_envs, sim.block,
             sim.sub.getTopic().c_str());
  }
}

void TrainerNode::on_join_timer(const ros::SteadyTimerEvent&) {
  for (const auto& sim : sims_) {
    if (sim->known) continue;
    if (!ros::service::exists(sim->info_service, false)) continue;
    EnvInfo info;
    if (!ros::service::call(sim->info_service, info) || !info.response.success) continue;
    sim->env = info.response;
    try {
      check_same_task(*sim);
      sim->known = true;
      {
        std::lock_guard<std::mutex> lock(agent_mutex_);
        sim->health.error.clear();
      }
      connect(*sim, lockstep_thread_);
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(30.0, "%s", e.what());
      std::lock_guard<std::mutex> lock(agent_mutex_);
      sim->health.error = e.what();  // also on /diagnostics, as long as it is refused
    }
  }
}

void TrainerNode::update_long_step_flags() {
  for (const auto& sim : sims_) {
    if (sim->block >= 0) {
      sim->long_step_next.store(run_->next_step_is_long(sim->block), std::memory_order_release);
    } else if (!blocks_) {
      sim->long_step_next.store(run_->next_step_is_long(), std::memory_order_release);
    }
  }
}

void TrainerNode::on_observation(Simulator& sim,
                                 const ros::MessageEvent<const EnvObservation>& event) {
  // Over TCPROS this runs in roscpp's network thread, where an exception would end the
  // process on the spot: the run is saved and the node ends through its shutdown path instead.
  try {
    handle_observation(sim, event);
  } catch (const std::exception& e) {
    ROS_FATAL("ppos_trainer: %s while answering %s; saving the run and shutting down", e.what(),
              sim.ns.c_str());
    abort_run(e.what());
  }
}

void TrainerNode::abort_run(const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(agent_mutex_);
    run_health_.error = "stopped: " + why;
    std::string message;
    if (!checkpoint_path_.empty() && run_->save(checkpoint_path_, &message))
      ROS_INFO("ppos_trainer: %s", message.c_str());
    if (episode_bag_) {
      episode_bag_->close();
      episode_bag_.reset();
    }
  }
  ros::requestShutdown();
}

void TrainerNode::handle_observation(Simulator& sim,
                                     const ros::MessageEvent<const EnvObservation>& event) {
  const EnvObservation& msg = *event.getConstMessage();
  LockstepStream& stream = sim.stream;
  if (!stream.accepts(event.getPublisherName())) {
    // Anyone can publish on the topic: forged steps would be learned from, and their
    // episodes published as the simulator's.
    ROS_WARN_THROTTLE(5.0,
                      "ppos_trainer: refused an observation published by %s (session %llx step "
                      "%llu): the simulator is %s; %llu refused so far",
                      event.getPublisherName().c_str(),
                      static_cast<unsigned long long>(msg.session),
                      static_cast<unsigned long long>(msg.step), stream.publisher().c_str(),
                      static_cast<unsigned long long>(stream.refused_foreign()));
    return;
  }
  sim.last_obs_ns.store(static_cast<std::int64_t>(ros::SteadyTime::now().toNSec()),
                        std::memory_order_relaxed);
  if (sim.stalled.exchange(false)) {
    ROS_INFO("ppos_trainer: the simulator %s answers again", sim.ns.c_str());
  }
  const std::size_t n = sim.env.num_envs, d = env_.obs_dim;
  if (msg.task != env_.task || msg.num_envs != sim.env.num_envs || msg.obs_dim != env_.obs_dim ||
      msg.observations.size() != n * d) {
    ROS_ERROR_THROTTLE(5.0,
                       "ppos_trainer: ignoring an observation of %s x %u (obs %u, %zu values) "
                       "from %s; training %s x %zu (obs %zu)",
                       msg.task.c_str(), msg.num_envs, msg.obs_dim, msg.observations.size(),
                       sim.ns.c_str(), env_.task.c_str(), n, d);
    return;
  }
  // The stream and the learner change under the lock only: a step that the delivering thread
  // took as short may have become long (another simulator's step brought the rollout's end
  // nearer while this one waited), and the watchdog may have dropped this simulator.
  std::unique_lock<std::mutex> lock(agent_mutex_);
  if (run_->finished()) return;
  const bool long_step = blocks_ ? run_->next_step_is_long(sim.block) : run_->next_step_is_long();
  if (blocks_ && long_step && ImmediateCallbackQueue::running_here()) {
    // An update, an evaluation or the run's end must not hold the network thread: hand the
    // message to the spinner, as the divert predicate would have done.
    ++sim.health.deferred;
    lock.unlock();
    Simulator* target = &sim;
    nh_.getCallbackQueue()->addCallback(
        boost::make_shared<DeferredCall>([this, target, event] { on_observation(*target, event); }),
        reinterpret_cast<std::uint64_t>(this));  // removed by the destructor if still queued
    return;
  }
  // Set until this function returns (the lock with it).
  struct LongStepMark {
    std::atomic<bool>* flag;
    ~LongStepMark() {
      if (flag) flag->store(false, std::memory_order_release);
    }
  } mark{long_step ? &long_step_running_ : nullptr};
  if (mark.flag) mark.flag->store(true, std::memory_order_release);
  if (sim.lose_stream.exchange(false)) stream.lose();  // dropped by the watchdog
  const StreamMessage kind =
      stream.classify(event.getPublisherName(), msg.session, msg.step, msg.is_reset);
  if (kind == StreamMessage::kAnswered) {
    // A republished step. The simulator republishes the step it waits on: if that is the one
    // answered last, its actions were lost on the way; send them again. Older steps are late
    // copies.
    const EnvAction::ConstPtr again = sim.last_actions;
    if (!again || again->session != msg.session || again->step != msg.step) return;
    ++sim.resent;
    const std::uint64_t resent = sim.resent;
    lock.unlock();
    ROS_WARN_THROTTLE(5.0,
                      "ppos_trainer: %s republished step %llu, already answered: its actions "
                      "were lost, sent again (%llu times so far)",
                      sim.ns.c_str(), static_cast<unsigned long long>(msg.step),
                      static_cast<unsigned long long>(resent));
    sim.action_pub.publish(again);
    return;
  }
  core::EnvStepView view;
  view.observations = msg.observations.data();
  if (starts_stream(kind)) {
    if (kind == StreamMessage::kNewSession) {
      ROS_WARN(
          "ppos_trainer: the simulator %s restarted (session %llx); episodes in progress "
          "are cut",
          sim.ns.c_str(), static_cast<unsigned long long>(msg.session));
    } else if (kind == StreamMessage::kGap) {
      ROS_WARN(
          "ppos_trainer: steps %llu to %llu of %s were not received; episodes in progress "
          "are cut",
          static_cast<unsigned long long>(stream.last_step() + 1),
          static_cast<unsigned long long>(msg.step - 1), sim.ns.c_str());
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
  if (sim.dropped) {
    if (!view.is_reset) return;  // cannot happen: a dropped stream was lost
    sim.dropped = false;
    ROS_WARN("ppos_trainer: the simulator %s is back (session %llx): taken back as a new session",
             sim.ns.c_str(), static_cast<unsigned long long>(msg.session));
  }
  SimulatorHealth& health = sim.health;
  const core::StepOutcome* outcome = nullptr;
  const std::int64_t received_ns = sim.last_obs_ns.load(std::memory_order_relaxed);
  if (sim.actions_sent_ns >= 0) health.wait_seconds += 1e-9 * (received_ns - sim.actions_sent_ns);
  sim.actions_sent_ns = -1;
  const long env_steps_before = run_->agent().env_steps();
  try {
    outcome = blocks_ ? &run_->step(sim.block, view) : &run_->step(view);
  } catch (const std::exception& e) {
    // Nothing was stored. The stream cannot go on from a bad state: ask for fresh episodes.
    ROS_ERROR("ppos_trainer: step %llu of %s refused: %s; resetting the simulator",
              static_cast<unsigned long long>(msg.step), sim.ns.c_str(), e.what());
    run_health_.error = "step " + std::to_string(msg.step) + " of " + sim.ns + " refused (" +
                        e.what() + "); waiting for the simulator's reset";
    stream.lose();
    lock.unlock();
    request_sim_reset(sim);
    return;
  }
  run_health_.error.clear();
  // This simulator's part of the rollout: the samples its steps added.
  const long added = run_->agent().env_steps() - env_steps_before;
  health.rollout_samples += added;
  for (const auto& other : sims_) other->health.rollout_total += added;
  if (outcome->update) {
    for (const auto& other : sims_) {
      SimulatorHealth& h = other->health;
      h.last_rollout_samples = h.rollout_samples;
      h.last_rollout_total = h.rollout_total;
      h.rollout_samples = h.rollout_total = 0;
    }
  }
  const ros::Time now = ros::Time::now();
  for (const core::EpisodeSummary& e : *outcome)
    episode_pub_.publish(to_message(e, env_.reward_term_names, now, sim.ns));
  if (outcome->update) {
    update_pub_.publish(to_message(*outcome->update, outcome->steps_per_second,
                                   outcome->update_seconds, run_->times(), now));
  }
  if (ImmediateCallbackQueue::running_here() &&
      (outcome->update || outcome->evaluation_due || outcome->actions == nullptr)) {
    ++health.long_steps_in_network_thread;
  }
  if (outcome->evaluation_due) evaluate(outcome->epoch);
  actions = outcome->actions;  // the learner's, unchanged until its next step
  update_long_step_flags();
  health.in_session = true;
  health.session = msg.session;
  if (actions != nullptr) {
    ++health.answered;
    sim.actions_sent_ns = static_cast<std::int64_t>(ros::SteadyTime::now().toNSec());
  }
  stream.answered(msg.session, msg.step);
  if (actions == nullptr) {
    lock.unlock();
    finish();
    return;
  }
  EnvAction::Ptr out(new EnvAction);
  out->header.stamp = msg.header.stamp;
  out->session = msg.session;
  out->step = msg.step;
  out->num_envs = sim.env.num_envs;
  out->act_dim = env_.act_dim;
  // [act_dim x N] column-major is the row-major [N x act_dim] the message carries. Copied
  // under the lock: with blocks, another simulator's step reuses the learner's storage.
  out->actions.assign(actions->data(), actions->data() + actions->size());
  const EnvAction::ConstPtr sent(out);
  sim.last_actions = sent;
  lock.unlock();
  sim.action_pub.publish(sent);
}

void TrainerNode::request_sim_reset(const Simulator& sim) {
  const std::string service = sim.reset_service;
  nh_.getCallbackQueue()->addCallback(
      boost::make_shared<DeferredCall>([service] {
        Reset reset;
        reset.request.seed = -1;
        if (!ros::service::call(service, reset)) {
          ROS_ERROR("ppos_trainer: the simulator's reset service %s did not answer",
                    service.c_str());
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
  o.task = env_.task;  // the simulator's name of it: a task file's path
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
    state.task = env_.task;
    state.qpos.assign(task.data()->qpos, task.data()->qpos + task.model()->nq);
    state.qvel.assign(task.data()->qvel, task.data()->qvel + task.model()->nv);
    episode_bag_->write("/ppos_eval/state", stamp, state);
  } else {
    bag_time_ = stamp + ros::Duration(1.0);  // a pause between recorded episodes
  }
}

void TrainerNode::finish() {
  {
    // A save_checkpoint call may be writing the same file: one writer of the learner at a time.
    std::lock_guard<std::mutex> lock(agent_mutex_);
    if (!run_->finish()) {  // logs the totals and writes the final checkpoint
      run_health_.error = "the final checkpoint could not be written";
    }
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
    // roslaunch stops the recorder (SIGINT) as soon as this required node is gone, and roscpp
    // does not flush its publishers' queues at shutdown: on a loaded machine the recorder then
    // missed the last evaluation. Subscribers get a moment to receive what was just published.
    ros::WallDuration(kShutdownGraceSeconds).sleep();
    ros::requestShutdown();
  }
}

bool TrainerNode::on_save_checkpoint(SaveCheckpoint::Request& req, SaveCheckpoint::Response& res) {
  res.path = req.path.empty() ? checkpoint_path_ : req.path;
  // Any node may call the service: it writes only into the checkpoint directory, not wherever a
  // caller asks (over a user's files).
  const std::string refusal = training::outside_directory(res.path, checkpoint_dir_);
  if (!refusal.empty()) {
    res.success = false;
    res.message = "refused: " + refusal + " (parameter " + pnh_.resolveName("checkpoint_dir") +
                  " sets the directory)";
    ROS_ERROR("ppos_trainer: save_checkpoint to '%s' %s", res.path.c_str(), res.message.c_str());
    return true;
  }
  // This runs on the service thread: wait until the learner is between steps.
  std::lock_guard<std::mutex> lock(agent_mutex_);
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
  res.peer = sims_[0]->stream.publisher();
  res.refused_foreign = 0;
  for (const auto& sim : sims_) res.refused_foreign += sim->stream.refused_foreign();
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
  for (const auto& entry : sims_) {
    Simulator* sim = entry.get();
    updater_.add("simulator " + sim->ns, [this, sim](
                                             diagnostic_updater::DiagnosticStatusWrapper& status) {
      std::lock_guard<std::mutex> lock(agent_mutex_);
      SimulatorHealth h = sim->health;
      h.node = sim->stream.publisher();
      h.seconds_since_observation =
          1e-9 * static_cast<double>(static_cast<std::int64_t>(ros::SteadyTime::now().toNSec()) -
                                     sim->last_obs_ns.load(std::memory_order_relaxed));
      h.stall_seconds = stall_warning_;
      h.finished = run_->finished();
      if (sim->dropped || !sim->known) h.in_session = false;
      fill_status(h, status);
      if (blocks_) {
        status.add("dropped", sim->dropped ? "true" : "false");
        status.add("joined", sim->known ? "true" : "false");
      }
    });
  }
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
  const std::int64_t now = static_cast<std::int64_t>(ros::SteadyTime::now().toNSec());
  std::lock_guard<std::mutex> lock(agent_mutex_);
  if (run_->finished()) return;
  for (const auto& entry : sims_) {
    Simulator& sim = *entry;
    if (!sim.known) continue;
    // With blocks, a simulator that leaves its actions unanswered is dropped from the
    // rollout, so that its pending actions do not hold the others' samples back.
    // (An observation that came during a long step and waits for the lock is not silence.)
    const std::int64_t heard =
        std::max(sim.actions_sent_ns, sim.last_obs_ns.load(std::memory_order_relaxed));
    if (blocks_ && !sim.dropped && sim.actions_sent_ns >= 0 &&
        1e-9 * static_cast<double>(now - heard) > sim_timeout_) {
      run_->trainer().drop_block(sim.block);
      sim.dropped = true;
      sim.actions_sent_ns = -1;
      sim.health.in_session = false;
      sim.lose_stream = true;
      ROS_WARN(
          "ppos_trainer: the simulator %s left its actions unanswered for %.1f s (sim_timeout): "
          "dropped from the rollout, its episodes in progress cut; it is taken back as a new "
          "session when it publishes again",
          sim.ns.c_str(), sim_timeout_);
    }
    if (sim.stalled) continue;
    if (1e-9 * static_cast<double>(now - sim.last_obs_ns.load(std::memory_order_relaxed)) >
        stall_warning_) {
      sim.stalled = true;
      ROS_WARN(
          "ppos_trainer: no observation from %s for %.0f s; waiting for the simulator (collected "
          "data are kept)",
          sim.ns.c_str(), stall_warning_);
    }
  }
}

}  // namespace ppos::nodes
