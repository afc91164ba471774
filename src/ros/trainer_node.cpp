#include "ppos/ros/trainer_node.hpp"

#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numeric>
#include <stdexcept>

#include "ppos/EnvState.h"
#include "ppos/Episode.h"
#include "ppos/Reset.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ppos/core/checkpoint.hpp"
#include "ppos/ros/body_transforms.hpp"
#include "ppos/ros/evaluation_message.hpp"
#include "ppos/ros/get_action_service.hpp"
#include "ppos/ros/parameters.hpp"
#include "ppos/ros/robot_markers.hpp"

namespace ppos::nodes {

namespace {

std::string default_checkpoint_path(const std::string& task, const std::string& method,
                                    std::uint64_t seed) {
  const char* ros_home = std::getenv("ROS_HOME");
  const char* home = std::getenv("HOME");
  const std::string dir = ros_home ? ros_home : std::string(home ? home : ".") + "/.ros";
  return dir + "/ppos_" + task + "_" + method + "_" + std::to_string(seed) + ".ckpt";
}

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

}  // namespace

TrainerNode::TrainerNode(ros::NodeHandle nh, ros::NodeHandle pnh, LockstepThread lockstep_thread)
    : nh_(nh), pnh_(pnh) {
  // Services get their own queue and thread so that get_action answers during updates.
  service_nh_ = pnh_;
  service_nh_.setCallbackQueue(&service_queue_);

  // Every parameter is checked before waiting for the simulator, so that a mistake stops the
  // launch at once: a misspelled key would otherwise be ignored.
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  check_known_parameters(pnh_.getNamespace(), names, known_parameters());
  checkpoint_every_ = read_at_least("checkpoint_every", 10, 0);
  epochs_ = read_at_least("epochs", 100, 0);
  const int test_episodes = read_at_least("test_episodes", 0, 0);
  const int test_threads = read_at_least("test_threads", 2, 1);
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
        default_checkpoint_path(env_.task, core::to_string(config.method), config.seed);
    check_writable_file(checkpoint_path_, "the default checkpoint");
  }
  const Eigen::Map<const core::Vector> low(env_.action_low.data(), env_.act_dim);
  const Eigen::Map<const core::Vector> high(env_.action_high.data(), env_.act_dim);

  if (resume) {
    core::LoadedCheckpoint loaded = core::load_checkpoint(checkpoint_path_);  // throws, naming it
    const auto task = loaded.metadata.find("task");
    if (task == loaded.metadata.end() || task->second != env_.task) {
      throw std::runtime_error("checkpoint '" + checkpoint_path_ + "' is for task '" +
                               (task == loaded.metadata.end() ? "?" : task->second) +
                               "', the simulator runs '" + env_.task + "'");
    }
    if (loaded.agent.obs_dim() != static_cast<int>(env_.obs_dim) ||
        loaded.agent.act_dim() != static_cast<int>(env_.act_dim) ||
        loaded.agent.num_envs() != static_cast<int>(env_.num_envs)) {
      throw std::runtime_error("checkpoint '" + checkpoint_path_ +
                               "' was trained with other dimensions or number of environments");
    }
    // The checkpoint's configuration is the run's: a parameter that asks for another value
    // (method, seed, alpha, any other field) is refused rather than silently dropped or applied.
    std::map<std::string, std::string> given;
    for (const std::string& key : core::PpoConfig::keys()) {
      XmlRpc::XmlRpcValue value;
      if (pnh_.getParam(key, value)) given[key] = param_to_text(value);
    }
    const std::vector<std::string> conflicts =
        resume_conflicts(loaded.agent.config(), given, static_cast<int>(env_.obs_dim));
    if (!conflicts.empty()) {
      std::string list;
      for (const std::string& c : conflicts) list += (list.empty() ? "" : "; ") + c;
      throw std::runtime_error("checkpoint '" + checkpoint_path_ +
                               "' cannot be resumed with other settings (" + list +
                               "): give the checkpoint's values (alpha:=default keeps its alpha), "
                               "or start a new run with resume:=false");
    }
    // The budget is the checkpoint's unless total_steps is given (train.launch sets it only
    // when total_steps:= is on its command line).
    const long saved_budget = loaded.agent.config().total_steps;
    if (pnh_.hasParam("total_steps") && config.total_steps != saved_budget) {
      ROS_WARN(
          "ppos_trainer: resuming with a new budget: %ld steps (total_steps given), the "
          "checkpoint's was %ld",
          config.total_steps, saved_budget);
      loaded.agent.set_total_steps(config.total_steps);
    } else {
      ROS_INFO("ppos_trainer: resuming with the checkpoint's budget of %ld steps", saved_budget);
    }
    alpha_setting_ = loaded.metadata.count("alpha_setting") ? loaded.metadata["alpha_setting"]
                                                            : loaded.agent.config().alpha;
    ROS_INFO("ppos_trainer: resuming '%s' at %ld steps, %ld updates", checkpoint_path_.c_str(),
             loaded.agent.env_steps(), loaded.agent.updates());
    trainer_ = std::make_unique<core::OnlineTrainer>(
        std::move(loaded.agent), static_cast<int>(env_.reward_term_names.size()));
  } else {
    trainer_ = std::make_unique<core::OnlineTrainer>(
        core::PpoAgent(config, static_cast<int>(env_.obs_dim), static_cast<int>(env_.act_dim), low,
                       high),
        static_cast<int>(env_.reward_term_names.size()));
  }

  action_pub_ = nh_.advertise<EnvAction>("actions", 4);
  episode_pub_ = pnh_.advertise<Episode>("episodes", 100);
  update_pub_ = pnh_.advertise<UpdateStats>("updates", 100);
  run_info_pub_ = pnh_.advertise<RunInfo>("run_info", 1, /*latch=*/true);
  evaluation_pub_ = pnh_.advertise<Evaluation>("evaluations", 100);
  publish_run_info();

  if (epochs_ > 0) {
    // Default sized to the budget: 10 episodes for the paper's 250k steps, up to the paper's
    // 100 for 2.5M, at least 5.
    const long budget = trainer_->agent().config().total_steps;
    const int sized = static_cast<int>(std::clamp(budget / 25000, 5L, 100L));
    const int episodes = test_episodes > 0 ? test_episodes : sized;
    evaluator_ = std::make_unique<evaluation::PolicyEvaluator>(
        env_.task, episodes, test_threads, trainer_->agent().config().seed + 1000003ULL,
        pnh_.param<std::string>("model_dir", ""));
    last_epoch_ = epoch_at(trainer_->agent().budget_used());
  }
  const std::string episode_bag = pnh_.param<std::string>("episode_bag", "");
  if (!episode_bag.empty() && evaluator_) {
    episode_bag_ =
        std::make_unique<rosbag::Bag>(episode_bag, rosbag::bagmode::Write);  // throws naming it
    bag_time_ = ros::Time(1.0);
    eval_frames_ = body_frame_names(evaluator_->pool().task(0).model(), "eval/");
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
        robot_markers(evaluator_->pool().task(0).model(), eval_frames_, "world", "eval"), latched);
    ROS_INFO("ppos_trainer: recording test episodes to %s", episode_bag.c_str());
  }

  trainer_->on_episode([this](const core::EpisodeSummary& e) {
    Episode msg;
    msg.header.stamp = ros::Time::now();
    msg.env = static_cast<std::uint32_t>(e.env);
    msg.episode_return = e.episode_return;
    msg.length = static_cast<std::uint32_t>(e.length);
    msg.terminated = e.terminated;
    msg.env_steps = static_cast<std::uint64_t>(e.env_steps);
    msg.reward_term_names = env_.reward_term_names;
    msg.reward_terms = e.reward_terms;
    msg.mean_entropy = e.mean_entropy;
    episode_pub_.publish(msg);
    recent_returns_.push_back(e.episode_return);
    if (recent_returns_.size() > 20) recent_returns_.pop_front();
  });
  trainer_->on_update([this](const core::UpdateStats& s, double steps_per_second,
                             double update_seconds) {
    UpdateStats msg;
    msg.header.stamp = ros::Time::now();
    msg.update = static_cast<std::uint64_t>(s.update_index);
    msg.env_steps = static_cast<std::uint64_t>(s.env_steps);
    msg.samples = static_cast<std::uint32_t>(s.samples);
    msg.minibatches = static_cast<std::uint32_t>(s.minibatches);
    msg.policy_loss = s.policy_loss;
    msg.value_loss = s.value_loss;
    msg.entropy = s.entropy;
    msg.approx_kl = s.approx_kl;
    msg.clip_fraction = s.clip_fraction;
    msg.max_ratio_deviation = s.max_ratio_deviation;
    msg.learning_rate = s.learning_rate;
    msg.grad_norm = s.grad_norm;
    msg.explained_variance = s.explained_variance;
    msg.steps_per_second = steps_per_second;
    msg.update_seconds = update_seconds;
    update_pub_.publish(msg);

    const long total = trainer_->agent().config().total_steps;
    const double elapsed = (ros::SteadyTime::now() - start_time_).toSec();
    const double rate = elapsed > 0 ? (s.env_steps - start_steps_) / elapsed : 0.0;
    const bool gradient_unit =
        trainer_->agent().config().budget_unit == core::BudgetUnit::kGradientSteps;
    if (gradient_unit) {  // the budget counts gradient steps: say where the run is in them
      ROS_INFO("ppos_trainer: %ld/%ld gradient steps (%.1f%%), %ld environment steps",
               s.gradient_steps, total, 100.0 * s.gradient_steps / total, s.env_steps);
    }
    const double mean_return =
        recent_returns_.empty()
            ? std::nan("")
            : std::accumulate(recent_returns_.begin(), recent_returns_.end(), 0.0) /
                  recent_returns_.size();
    ROS_INFO(
        "ppos_trainer: %ld/%ld steps (%.1f%%) | %.0f steps/s | %s left | return %.2f (last %zu) | "
        "entropy %.3f | clip %.3f | max|r-1| %.3f",
        s.env_steps, total, 100.0 * s.env_steps / total, rate,
        format_duration(rate > 0 ? (total - s.env_steps) / rate : NAN).c_str(), mean_return,
        recent_returns_.size(), s.entropy, s.clip_fraction, s.max_ratio_deviation);
    if (checkpoint_every_ > 0 && s.update_index % checkpoint_every_ == 0)
      save(checkpoint_path_, nullptr);
  });

  get_action_srv_ = service_nh_.advertiseService("get_action", &TrainerNode::on_get_action, this);
  save_srv_ =
      service_nh_.advertiseService("save_checkpoint", &TrainerNode::on_save_checkpoint, this);
  info_srv_ = service_nh_.advertiseService("env_info", &TrainerNode::on_env_info, this);
  service_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &service_queue_);
  service_spinner_->start();

  start_time_ = ros::SteadyTime::now();
  start_steps_ = trainer_->agent().env_steps();
  last_obs_ns_ = static_cast<std::int64_t>(start_time_.toNSec());
  long_step_next_ = next_step_is_long();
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
  const core::PpoAgent& agent = trainer_->agent();
  ROS_INFO(
      "ppos_trainer: %s on %s (obs %u, act %u, %u envs), alpha %.4f (%s), eps %.2f, seed %llu, "
      "budget %ld steps; checkpoint %s",
      core::to_string(agent.config().method).c_str(), env_.task.c_str(), env_.obs_dim, env_.act_dim,
      env_.num_envs, agent.alpha(), alpha_setting_.c_str(), agent.config().eps,
      static_cast<unsigned long long>(agent.config().seed), agent.config().total_steps,
      checkpoint_path_.c_str());
  if (trainer_->finished()) finish();
}

TrainerNode::~TrainerNode() {
  // Waits for an observation callback in progress in a delivering thread; none starts after.
  obs_sub_.shutdown();
  nh_.getCallbackQueue()->removeByID(reinterpret_cast<std::uint64_t>(this));  // DeferredCalls
  if (service_spinner_) service_spinner_->stop();
  // Shutdown checkpoint (a finished run has written its final one already).
  if (trainer_ && !trainer_->finished() && !checkpoint_path_.empty())
    save(checkpoint_path_, nullptr);
}

std::set<std::string> TrainerNode::known_parameters() {
  const std::vector<std::string> fields = core::PpoConfig::keys();
  std::set<std::string> known(fields.begin(), fields.end());
  // The node's own parameters (see the class comment), and the per-task alphas of the configs.
  for (const char* key :
       {"sim", "alpha_ppos", "alpha_pporb", "checkpoint", "checkpoint_every", "resume",
        "shutdown_when_done", "stall_warning", "lockstep_cpu", "epochs", "test_episodes",
        "test_threads", "model_dir", "episode_bag", "record_every"}) {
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
  // "default": the task's Table 2 value for PPOS, the PPORB authors' 0.3 for PPORB.
  XmlRpc::XmlRpcValue alpha_value;  // a string ("auto", "default") or a number
  alpha_setting_ = pnh_.getParam("alpha", alpha_value) ? param_to_text(alpha_value) : "default";
  std::string alpha = alpha_setting_;
  if (alpha == "default") {
    const std::string key =
        config.method == core::ClipMethod::kPporb ? "alpha_pporb" : "alpha_ppos";
    XmlRpc::XmlRpcValue v;
    alpha = pnh_.getParam(key, v) ? param_to_text(v)
                                  : (config.method == core::ClipMethod::kPporb ? "0.3" : "auto");
  }
  config.set("alpha", alpha);
  const double resolved = config.resolved_alpha(static_cast<int>(info.obs_dim));
  if (!std::isfinite(resolved) || resolved < 0.0) {
    throw std::invalid_argument("parameter '" + pnh_.resolveName("alpha") + "' (" + alpha_setting_ +
                                "): alpha must be a finite number >= 0, got " + alpha);
  }
  config.num_envs = static_cast<int>(info.num_envs);
  config.validate();
  return config;
}

void TrainerNode::publish_run_info() {
  const core::PpoAgent& agent = trainer_->agent();
  RunInfo msg;
  msg.header.stamp = ros::Time::now();
  msg.task = env_.task;
  msg.method = core::to_string(agent.config().method);
  msg.alpha = agent.alpha();
  msg.alpha_setting = alpha_setting_;
  msg.eps = agent.config().eps;
  msg.seed = agent.config().seed;
  msg.total_steps = static_cast<std::uint64_t>(agent.config().total_steps);
  msg.obs_dim = env_.obs_dim;
  msg.act_dim = env_.act_dim;
  msg.num_envs = env_.num_envs;
  msg.ppos_version = PPOS_VERSION;
  msg.config = agent.config().to_text();
  run_info_pub_.publish(msg);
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
  if (trainer_->finished()) return;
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
  try {
    actions = trainer_->step(view);
  } catch (const std::exception& e) {
    // Nothing was stored. The stream cannot go on from a bad state: ask for fresh episodes.
    ROS_ERROR("ppos_trainer: step %llu refused: %s; resetting the simulator",
              static_cast<unsigned long long>(msg.step), e.what());
    stream_.lose();
    lock.unlock();
    request_sim_reset();
    return;
  }
  maybe_evaluate();
  long_step_next_.store(next_step_is_long(), std::memory_order_release);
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

bool TrainerNode::next_step_is_long() const {
  if (trainer_->next_step_updates()) return true;
  if (!evaluator_ || trainer_->finished()) return false;
  const core::PpoAgent& agent = trainer_->agent();
  // maybe_evaluate's test; a gradient-step budget moves only in updates, predicted above.
  const bool env_unit = agent.config().budget_unit == core::BudgetUnit::kEnvSteps;
  return epoch_at(agent.budget_used() + (env_unit ? agent.num_envs() : 0)) > last_epoch_;
}

long TrainerNode::epoch_at(long budget_used) const {
  return budget_used * epochs_ / trainer_->agent().config().total_steps;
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

void TrainerNode::maybe_evaluate() {
  if (!evaluator_) return;
  const core::PpoAgent& agent = trainer_->agent();
  const long epoch = epoch_at(agent.budget_used());
  if (epoch <= last_epoch_) return;
  last_epoch_ = epoch;
  core::DeterministicPolicy policy(agent);  // normaliser statistics frozen as they are now
  const bool record = episode_bag_ && epoch % record_every_ == 0;
  const auto start = ros::SteadyTime::now();
  evaluation::EvaluationResult r;
  try {
    r = evaluator_->evaluate(
        policy,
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
  Evaluation msg = to_evaluation_message(r);
  msg.epoch = static_cast<std::uint32_t>(epoch);
  msg.env_steps = static_cast<std::uint64_t>(agent.env_steps());
  evaluation_pub_.publish(msg);
  ROS_INFO(
      "ppos_trainer: epoch %ld/%d at %ld steps: test return %.2f +- %.2f over %zu episodes (%.2f "
      "s)",
      epoch, epochs_, agent.env_steps(), r.mean_return, r.std_return, r.returns.size(),
      (ros::SteadyTime::now() - start).toSec());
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
  const core::PpoAgent& agent = trainer_->agent();
  const double elapsed = (ros::SteadyTime::now() - start_time_).toSec();
  ROS_INFO("ppos_trainer: done: %ld steps, %ld updates, %ld episodes in %.1f s", agent.env_steps(),
           agent.updates(), trainer_->episodes(), elapsed);
  std::string message;
  if (save(checkpoint_path_, &message)) ROS_INFO("ppos_trainer: %s", message.c_str());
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
        agent.config().total_steps);
    ros::requestShutdown();
  }
}

bool TrainerNode::save(const std::string& path, std::string* message) {
  const core::PpoAgent& agent = trainer_->agent();
  try {
    core::save_checkpoint(path, agent,
                          {{"task", env_.task},
                           {"method", core::to_string(agent.config().method)},
                           {"alpha_setting", alpha_setting_},
                           {"reward_term_names", [&] {
                              std::string s;
                              for (const auto& t : env_.reward_term_names)
                                s += (s.empty() ? "" : ",") + t;
                              return s;
                            }()}});
    if (message)
      *message =
          "checkpoint written to " + path + " at " + std::to_string(agent.env_steps()) + " steps";
    return true;
  } catch (const std::exception& e) {
    ROS_ERROR("ppos_trainer: %s", e.what());
    if (message) *message = e.what();
    return false;
  }
}

bool TrainerNode::on_save_checkpoint(SaveCheckpoint::Request& req, SaveCheckpoint::Response& res) {
  // This runs on the service thread: wait until the learner is between steps.
  std::lock_guard<std::mutex> lock(agent_mutex_);
  res.path = req.path.empty() ? checkpoint_path_ : req.path;
  res.success = save(res.path, &res.message);
  return true;
}

bool TrainerNode::on_get_action(GetAction::Request& req, GetAction::Response& res) {
  const auto snapshot = trainer_->policy_snapshot();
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

void TrainerNode::on_watchdog(const ros::SteadyTimerEvent&) {
  {
    std::lock_guard<std::mutex> lock(agent_mutex_);
    if (trainer_->finished()) return;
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
