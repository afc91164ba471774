#include "ppos/ros/sim_node.hpp"

#include <rosgraph_msgs/Clock.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "ppos/ros/body_transforms.hpp"
#include "ppos/ros/diagnostic_conversion.hpp"
#include "ppos/ros/launch_end.hpp"
#include "ppos/ros/message_conversion.hpp"
#include "ppos/ros/parameters.hpp"
#include "ppos/ros/robot_markers.hpp"

namespace ppos::nodes {

namespace {
std::uint64_t new_session_id() {
  // Distinct per process start, so that a restarted simulator is recognised.
  std::random_device rd;
  return (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^
         static_cast<std::uint64_t>(ros::WallTime::now().toNSec());
}
}  // namespace

SimNode::SimNode(ros::NodeHandle nh, ros::NodeHandle pnh, LockstepThread lockstep_thread)
    : nh_(nh), pnh_(pnh), updater_(nh, pnh, pnh.getNamespace()) {
  // Callbacks may start as soon as the subscription exists.
  std::lock_guard<std::mutex> lock(mutex_);
  task_name_ = pnh_.param<std::string>("task", "HalfCheetah");
  const int num_envs = pnh_.param("num_envs", 8);
  const int num_threads = pnh_.param("num_threads", 2);
  seed_ = static_cast<std::uint64_t>(pnh_.param("seed", 0));
  const std::string mode = pnh_.param<std::string>("mode", "lockstep");
  if (mode != "lockstep" && mode != "realtime" && mode != "robot") {
    throw std::invalid_argument("parameter '" + pnh_.resolveName("mode") +
                                "' must be lockstep, realtime or robot, got '" + mode + "'");
  }
  lockstep_ = mode == "lockstep";
  robot_ = mode == "robot";
  if (robot_ && num_envs != 1) {
    throw std::invalid_argument("parameter '" + pnh_.resolveName("num_envs") + "' is " +
                                std::to_string(num_envs) +
                                ": robot mode simulates one environment (num_envs 1)");
  }
  envs::TaskOptions options;
  options.zero_contact_forces = pnh_.param("zero_contact_forces", false);
  options.clamp_actions = pnh_.param("clamp_actions", true);
  options.randomise = pnh_.param("randomise", true);  // a task file's domain randomisation
  task_options_ = envs::to_text(options);
  model_dir_ = pnh_.param<std::string>("model_dir", "");
  pool_ = std::make_unique<envs::EnvPool>(task_name_, num_envs, num_threads, seed_, model_dir_,
                                          options);
  // A task file by its absolute path (or its name in the task search path): what the trainer
  // builds its test environments from and checks every observation against.
  task_name_ = pool_->task_reference();
  parameter_names_ = pool_->episode_parameter_names();
  pnh_.getParam("worker_cpus", worker_cpus_);
  pin_workers();
  use_sim_time_ = ros::param::param("/use_sim_time", false);
  // One simulator drives /clock; others in the same system set publish_clock to false.
  publish_clock_ = pnh_.param("publish_clock", use_sim_time_);
  republish_period_ = pnh_.param("republish_period", 1.0);
  const std::string trainer = pnh_.param<std::string>("trainer", "");
  if (!trainer.empty()) trainer_ = ros::names::resolve(trainer);

  const double dt = pool_->task(0).dt();
  const double tf_rate = pnh_.param("tf_rate", 20.0);
  tf_every_ = tf_rate > 0.0 ? std::max(1, static_cast<int>(std::lround(1.0 / (tf_rate * dt)))) : 0;
  tf_envs_ = std::clamp(pnh_.param("tf_envs", 1), 0, num_envs);
  world_frame_ = pnh_.param<std::string>("world_frame", "world");
  // By default the node's namespace: simulators of trainings in different namespaces share one
  // tf tree without their frames colliding; in the root namespace the frames stay `env<k>/...`.
  tf_prefix_ = normalised_tf_prefix(pnh_.param<std::string>("tf_prefix", nh_.getNamespace()));
  for (int e = 0; e < tf_envs_; ++e) {
    body_frames_.push_back(body_frame_names(pool_->task(0).model(), env_frame_prefix(e)));
  }
  if (tf_every_ > 0 && tf_envs_ > 0) tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();

  // RViz: the geometry of the environments in ~visual_envs [[0]] as one latched MarkerArray,
  // in the body frames broadcast on tf (namespace env<k>).
  std::vector<int> visual_envs{0};
  pnh_.getParam("visual_envs", visual_envs);
  visualization_msgs::MarkerArray markers;
  for (const int e : visual_envs) {
    if (e < 0 || e >= num_envs) {
      throw std::invalid_argument("parameter '" + pnh_.resolveName("visual_envs") + "': env " +
                                  std::to_string(e) + " is not in 0.." +
                                  std::to_string(num_envs - 1));
    }
    if (!tf_ || e >= tf_envs_) {
      ROS_WARN("ppos_sim: visual env %d has no tf frames (tf_rate %.1f, tf_envs %d)", e, tf_rate,
               tf_envs_);
    }
    const mjModel* model = pool_->task(e).model();
    const auto env_markers = robot_markers(model, body_frame_names(model, env_frame_prefix(e)),
                                           world_frame_, "env" + std::to_string(e));
    markers.markers.insert(markers.markers.end(), env_markers.markers.begin(),
                           env_markers.markers.end());
  }
  markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("robot_markers", 1, true);
  markers_pub_.publish(markers);

  if (publish_clock_) clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 4);
  if (robot_) {
    // A robot's topics: its joint state and base pose out, a joint-group command in.
    robot_messages_ = std::make_unique<RobotStateMessages>(pool_->task(0).model(), world_frame_,
                                                           env_frame_prefix(0));
    for (const std::string& joint : robot_messages_->skipped()) {
      ROS_WARN("ppos_sim: joint '%s' (ball, or a second free joint) is not published",
               joint.c_str());
    }
    joint_state_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 4);
    if (robot_messages_->has_base()) odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 4);
    episode_pub_ = pnh_.advertise<Episode>("episodes", 16);
    robot_episode_ = core::EpisodeTracker(1, pool_->num_reward_terms());
    ros::SubscribeOptions commands;
    commands.initByFullCallbackType<const ros::MessageEvent<const std_msgs::Float64MultiArray>&>(
        "command", 4, [this](const ros::MessageEvent<const std_msgs::Float64MultiArray>& event) {
          on_command(event);
        });
    commands.transport_hints = ros::TransportHints().tcpNoDelay();
    command_sub_ = nh_.subscribe(commands);
  } else {
    obs_pub_ = nh_.advertise<EnvObservation>("observations", 4);
    ros::SubscribeOptions actions;
    // The whole event: its publisher's caller id decides whether the action is the owner's.
    actions.initByFullCallbackType<const ros::MessageEvent<const EnvAction>&>(
        "actions", 32,
        [this](const ros::MessageEvent<const EnvAction>& event) { on_action(event); });
    actions.transport_hints = ros::TransportHints().tcpNoDelay();
    if (lockstep_ && lockstep_thread == LockstepThread::kDelivering) {
      action_queue_ = std::make_unique<ImmediateCallbackQueue>(nh_.getCallbackQueue());
      actions.callback_queue = action_queue_.get();
    }
    action_sub_ = nh_.subscribe(actions);
  }
  apply_lockstep_cpu(pnh_, lockstep_cpu_parameter(pnh_), action_queue_.get());

  info_srv_ = pnh_.advertiseService("env_info", &SimNode::on_env_info, this);
  reset_srv_ = pnh_.advertiseService("reset", &SimNode::on_reset, this);

  last_actions_.assign(static_cast<std::size_t>(num_envs * pool_->act_dim()), 0.0);
  start_session();
  if (lockstep_) {
    if (republish_period_ > 0.0) {
      republish_timer_ = nh_.createSteadyTimer(ros::WallDuration(republish_period_ / 2.0),
                                               &SimNode::on_republish, this);
    }
  } else {
    const double factor = std::max(1e-3, pnh_.param("realtime_factor", 1.0));
    realtime_timer_ =
        nh_.createSteadyTimer(ros::WallDuration(dt / factor), &SimNode::on_realtime_tick, this);
  }
  // Health: a status every ~diagnostic_period seconds of wall clock, forced from a steady
  // timer, because the updater's own schedule reads ros::Time, which is simulated time (this
  // node's own /clock) under /use_sim_time.
  diagnostic_stall_ = pnh_.param("diagnostic_stall", 5.0);
  updater_.setHardwareID(task_name_ + " in " + pnh_.getNamespace());
  updater_.add("simulation", [this](diagnostic_updater::DiagnosticStatusWrapper& status) {
    std::lock_guard<std::mutex> lock(mutex_);
    fill_status(health(), status);
  });
  last_action_ = reported_at_ = ros::SteadyTime::now();
  diagnostic_timer_ =
      nh_.createSteadyTimer(ros::WallDuration(updater_.getPeriod()),
                            [this](const ros::SteadyTimerEvent&) { updater_.force_update(); });
  ROS_INFO("ppos_sim: %s x %d (%s, %d threads, seed %llu), obs %d, act %d, dt %.4f s",
           task_name_.c_str(), num_envs, mode.c_str(), pool_->num_threads(),
           static_cast<unsigned long long>(seed_), pool_->obs_dim(), pool_->act_dim(), dt);
}

std::string SimNode::env_frame_prefix(int env) const {
  return tf_prefix_ + "env" + std::to_string(env) + "/";
}

void SimNode::pin_workers() {
  if (worker_cpus_.empty()) return;
  try {
    pool_->pin_workers(worker_cpus_);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("parameter '" + pnh_.resolveName("worker_cpus") + "': " + e.what());
  }
}

SimNode::~SimNode() {
  diagnostic_timer_.stop();
  // Waits for a callback in progress in a delivering thread; none starts after.
  action_sub_.shutdown();
  command_sub_.shutdown();
}

void SimNode::start_session() {
  session_ = new_session_id();
  step_ = 0;
  owner_ = trainer_;  // empty: the first node whose action is applied
  driver_.clear();
  const std::size_t n = static_cast<std::size_t>(pool_->num_envs());
  const std::size_t d = static_cast<std::size_t>(pool_->obs_dim());
  batch_.obs.resize(n * d);
  batch_.final_obs.assign(n * d, 0.0);
  batch_.reward.assign(n, 0.0);
  batch_.terminated.assign(n, 0);
  batch_.truncated.assign(n, 0);
  batch_.reward_terms.assign(n * static_cast<std::size_t>(pool_->num_reward_terms()), 0.0);
  pool_->reset(batch_.obs.data());
  std::fill(last_actions_.begin(), last_actions_.end(), 0.0);
  if (robot_) {
    robot_episode_.clear();  // an episode cut by a reset is not reported
    publish_robot_state();
  } else {
    publish_observation(true);
  }
  publish_clock_and_tf();
}

void SimNode::publish_robot_state() {
  const ros::Time stamp = use_sim_time_ ? ros::Time(sim_time_) : ros::Time::now();
  const mjData* d = pool_->task(0).data();
  auto joints = boost::make_shared<sensor_msgs::JointState>();
  robot_messages_->fill_joint_state(d, stamp, *joints);
  joint_state_pub_.publish(joints);
  if (robot_messages_->has_base()) {
    auto odom = boost::make_shared<nav_msgs::Odometry>();
    robot_messages_->fill_odometry(d, stamp, *odom);
    odom_pub_.publish(odom);
  }
  last_publish_ = ros::SteadyTime::now();
}

void SimNode::account_robot_episode() {
  robot_episode_.add(0, batch_.reward[0], batch_.reward_terms.data());
  if (!batch_.terminated[0] && !batch_.truncated[0]) return;
  core::EpisodeSummary e;
  robot_episode_.end(0, e);
  e.terminated = batch_.terminated[0] != 0;
  e.env_steps = static_cast<long>(steps_total_);
  const auto p = static_cast<std::ptrdiff_t>(pool_->num_episode_parameters());
  e.parameter_values.assign(batch_.episode_parameters.begin(),
                            batch_.episode_parameters.begin() + p);  // env 0's: the finished one's
  const ros::Time stamp = use_sim_time_ ? ros::Time(sim_time_) : ros::Time::now();
  episode_pub_.publish(to_message(e, pool_->task(0).reward_term_names(), stamp, pnh_.getNamespace(),
                                  parameter_names_));
  ROS_INFO("ppos_sim: episode return %.3f over %ld steps (%s)", e.episode_return, e.length,
           e.terminated ? "terminated" : "time limit");
}

void SimNode::publish_observation(bool is_reset) {
  ObservationFields f;
  f.session = session_;
  f.step = step_;
  f.is_reset = is_reset;
  f.task = task_name_;
  f.num_envs = pool_->num_envs();
  f.obs_dim = pool_->obs_dim();
  f.actions_from = is_reset ? std::string() : driver_;
  f.frame_id = world_frame_;
  const ros::Time stamp = use_sim_time_ ? ros::Time(sim_time_) : ros::Time::now();
  // Shared pointer: within a nodelet manager subscribers get it without serialisation.
  obs_pub_.publish(boost::make_shared<const EnvObservation>(
      to_message(f, batch_, pool_->task(0).reward_term_names(), stamp, parameter_names_)));
  last_was_reset_ = is_reset;
  last_publish_ = ros::SteadyTime::now();
}

void SimNode::publish_clock_and_tf() {
  if (publish_clock_) {
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(sim_time_);
    clock_pub_.publish(clock);
  }
  if (!tf_ || step_ % static_cast<std::uint64_t>(tf_every_) != 0) return;
  const ros::Time stamp = use_sim_time_ ? ros::Time(sim_time_) : ros::Time::now();
  std::vector<geometry_msgs::TransformStamped> transforms;
  for (int e = 0; e < tf_envs_; ++e) {
    append_body_transforms(pool_->task(e).model(), pool_->task(e).data(),
                           body_frames_[static_cast<std::size_t>(e)], world_frame_, stamp,
                           transforms);
  }
  tf_->sendTransform(transforms);
}

void SimNode::step_and_publish(const double* actions) {
  pool_->step(actions, batch_);  // validates every action first; throws without stepping
  ++step_;
  ++steps_total_;
  sim_time_ += pool_->task(0).dt();
  if (robot_) {
    account_robot_episode();
    publish_robot_state();
  } else {
    publish_observation(false);
  }
  publish_clock_and_tf();
}

void SimNode::on_command(const ros::MessageEvent<const std_msgs::Float64MultiArray>& event) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (ended_) return;
  const std::vector<double>& command = event.getConstMessage()->data;
  const std::string& sender = event.getPublisherName();
  ++action_messages_;
  if (!owner_.empty() && sender != owner_) {
    ++refused_foreign_;
    ROS_WARN_THROTTLE(5.0,
                      "ppos_sim: refused a command published by %s: commands are taken from %s "
                      "only; %llu refused so far",
                      sender.c_str(), owner_.c_str(),
                      static_cast<unsigned long long>(refused_foreign_));
    return;
  }
  try {
    pool_->task(0).validate_action(command.data(), static_cast<int>(command.size()));
  } catch (const std::invalid_argument& e) {
    ++refused_invalid_;
    ROS_ERROR_THROTTLE(5.0, "ppos_sim: refused a command: %s; %llu refused so far", e.what(),
                       static_cast<unsigned long long>(refused_invalid_));
    return;
  }
  last_actions_ = command;  // applied from the next step on, until the next command
  driver_ = sender;
  last_action_ = ros::SteadyTime::now();
}

void SimNode::on_action(const ros::MessageEvent<const EnvAction>& event) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (ended_) return;
  const training::ActionsOut msg = to_actions(*event.getConstMessage());
  const std::size_t values = event.getConstMessage()->actions.size();
  const std::string& sender = event.getPublisherName();
  const std::size_t expected = last_actions_.size();
  ++action_messages_;
  if (!owner_.empty() && sender != owner_) {
    // Applied, it would step the session with an action its trainer never chose (and the
    // trainer's own would then be refused as stale).
    ++refused_foreign_;
    ROS_WARN_THROTTLE(5.0,
                      "ppos_sim: refused an action published by %s for session %llx step %llu: "
                      "the session is answered by %s; %llu refused so far",
                      sender.c_str(), static_cast<unsigned long long>(msg.session),
                      static_cast<unsigned long long>(msg.step), owner_.c_str(),
                      static_cast<unsigned long long>(refused_foreign_));
    return;
  }
  if (msg.finished && msg.session == session_) {
    // The trainer has spent its budget: nothing more comes. End, and the launch with it.
    // The timers go on, idle: stopping one here could wait for its callback, which waits for
    // the mutex held here.
    ended_ = true;
    ROS_INFO("ppos_sim: %s says the run is over: the simulator ends", sender.c_str());
    end_launch_or_node();
    return;
  }
  if (lockstep_ && (msg.session != session_ || msg.step != step_)) {
    ++refused_stale_;
    ROS_WARN_THROTTLE(
        5.0,
        "ppos_sim: refused an action for session %llx step %llu (now %llx step %llu); %llu refused "
        "so far",
        static_cast<unsigned long long>(msg.session), static_cast<unsigned long long>(msg.step),
        static_cast<unsigned long long>(session_), static_cast<unsigned long long>(step_),
        static_cast<unsigned long long>(refused_stale_));
    return;
  }
  if (values != expected || msg.finished) {
    ++refused_invalid_;
    ROS_ERROR_THROTTLE(5.0,
                       "ppos_sim: refused an action message with %zu values, expected %zu (%d envs "
                       "x %d); %llu refused so far",
                       values, expected, pool_->num_envs(), pool_->act_dim(),
                       static_cast<unsigned long long>(refused_invalid_));
    return;
  }
  try {
    if (lockstep_) {
      driver_ = sender;  // the observation of this step says whose actions made it
      step_and_publish(msg.actions);
      last_action_ = ros::SteadyTime::now();
      if (owner_.empty()) {
        // The first node to answer the session owns it.
        owner_ = sender;
        ROS_INFO("ppos_sim: session %llx is answered by %s; actions of other nodes are refused",
                 static_cast<unsigned long long>(session_), owner_.c_str());
      }
    } else {
      // Realtime: validate now, apply from the timer until the next message.
      const int act_dim = pool_->act_dim();
      for (int i = 0; i < pool_->num_envs(); ++i) {
        pool_->task(i).validate_action(msg.actions + static_cast<std::ptrdiff_t>(i) * act_dim,
                                       act_dim);
      }
      last_actions_.assign(msg.actions, msg.actions + values);
      driver_ = sender;
      last_action_ = ros::SteadyTime::now();
    }
  } catch (const std::invalid_argument& e) {
    ++refused_invalid_;
    ROS_ERROR_THROTTLE(5.0, "ppos_sim: refused an action message: %s; %llu refused so far",
                       e.what(), static_cast<unsigned long long>(refused_invalid_));
  }
}

void SimNode::on_realtime_tick(const ros::SteadyTimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (ended_) return;
  step_and_publish(last_actions_.data());
}

void SimNode::on_republish(const ros::SteadyTimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  // A lockstep simulator whose observation went unanswered sends it again, so that a trainer
  // that subscribed late (or restarted) still gets the step it must answer.
  if (!ended_ && (ros::SteadyTime::now() - last_publish_).toSec() >= republish_period_) {
    publish_observation(last_was_reset_);
  }
}

SimHealth SimNode::health() {
  SimHealth h;
  h.task = task_name_;
  h.node = pnh_.getNamespace();
  h.lockstep = lockstep_;
  h.robot = robot_;
  h.num_envs = pool_->num_envs();
  h.session = session_;
  h.step = step_;
  h.total = {steps_total_, action_messages_, refused_stale_, refused_invalid_, refused_foreign_};
  h.period = h.total.since(reported_);
  const ros::SteadyTime now = ros::SteadyTime::now();
  h.period_seconds = (now - reported_at_).toSec();
  h.seconds_since_action = (now - last_action_).toSec();
  h.stall_seconds = diagnostic_stall_;
  h.pool_error = pool_error_;
  reported_ = h.total;
  reported_at_ = now;
  return h;
}

bool SimNode::on_env_info(EnvInfo::Request&, EnvInfo::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  const envs::Task& t = pool_->task(0);
  res.task = task_name_;
  res.obs_dim = static_cast<std::uint32_t>(pool_->obs_dim());
  res.act_dim = static_cast<std::uint32_t>(pool_->act_dim());
  res.action_low = t.action_low();
  res.action_high = t.action_high();
  res.dt = t.dt();
  res.num_envs = static_cast<std::uint32_t>(pool_->num_envs());
  res.reward_term_names = t.reward_term_names();
  res.task_options = task_options_;
  res.parameter_names = parameter_names_;
  res.mode = lockstep_ ? "lockstep" : (robot_ ? "robot" : "realtime");
  res.session = session_;
  res.step = step_;
  res.refused_stale = refused_stale_;
  res.refused_invalid = refused_invalid_;
  res.node = ros::this_node::getName();
  res.peer = owner_;
  res.refused_foreign = refused_foreign_;
  res.observations_topic = obs_pub_.getTopic();
  res.actions_topic = action_sub_.getTopic();
  res.success = true;
  return true;
}

bool SimNode::on_reset(Reset::Request& req, Reset::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (req.seed >= 0) {
    seed_ = static_cast<std::uint64_t>(req.seed);
    try {
      envs::TaskOptions options = pool_->task(0).options();
      pool_ = std::make_unique<envs::EnvPool>(task_name_, pool_->num_envs(), pool_->num_threads(),
                                              seed_, model_dir_, options);
      pin_workers();
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
      pool_error_ = "rebuilding it with seed " + std::to_string(req.seed) + ": " + e.what();
      ROS_ERROR("ppos_sim: reset failed: %s", e.what());
      return true;
    }
  }
  pool_error_.clear();
  start_session();
  res.success = true;
  res.message = "reset " + std::to_string(pool_->num_envs()) + " environments, session " +
                std::to_string(session_);
  return true;
}

}  // namespace ppos::nodes
