// ppos_policy's controller mode: a robot's joint states in, joint-group commands out.

#include "ppos/ros/policy_controller.hpp"

#include <std_msgs/Float64MultiArray.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ppos/envs/task_registry.hpp"
#include "ppos/ros/diagnostic_conversion.hpp"

namespace ppos::nodes {

namespace {

double steady_seconds() {
  return ros::SteadyTime::now().toSec();
}

bool all_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double x) { return std::isfinite(x); });
}

}  // namespace

PolicyController::PolicyController(ros::NodeHandle nh, ros::NodeHandle pnh,
                                   const core::DeterministicPolicy& policy, const std::string& task,
                                   const std::string& checkpoint)
    : nh_(nh), pnh_(pnh), policy_(policy), updater_(nh, pnh, pnh.getNamespace()) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string task_name = pnh_.param<std::string>("task", task);
  envs::TaskOptions options;
  options.randomise = false;  // the nominal model: no observation noise
  options.zero_contact_forces = pnh_.param("zero_contact_forces", false);
  measured_ = std::make_unique<envs::MeasuredObservation>(
      envs::make_task(task_name, pnh_.param<std::string>("model_dir", ""), options));
  const envs::Task& t = measured_->task();
  if (t.obs_dim() != policy_.obs_dim() || t.act_dim() != policy_.act_dim()) {
    throw std::invalid_argument(
        "checkpoint '" + checkpoint + "' (obs " + std::to_string(policy_.obs_dim()) + ", act " +
        std::to_string(policy_.act_dim()) + ") does not fit task '" + task_name + "' (obs " +
        std::to_string(t.obs_dim()) + ", act " + std::to_string(t.act_dim()) + ")");
  }
  rate_ = pnh_.param("rate", 1.0 / t.dt());
  if (!(rate_ > 0.0) || !std::isfinite(rate_)) {
    throw std::invalid_argument("parameter '" + pnh_.resolveName("rate") +
                                "' must be a number > 0, got " + std::to_string(rate_));
  }
  const double timeout = pnh_.param("state_timeout", 3.0 * t.dt());
  const std::string safe = pnh_.param<std::string>("safe_command", "zero");
  try {
    watchdog_ = std::make_unique<CommandWatchdog>(t.act_dim(), timeout, parse_safe_command(safe),
                                                  pnh_.param("enabled", false));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("parameters '" + pnh_.resolveName("state_timeout") + "', '" +
                                pnh_.resolveName("safe_command") + "': " + e.what());
  }
  obs_.assign(static_cast<std::size_t>(t.obs_dim()), 0.0);
  command_.assign(static_cast<std::size_t>(t.act_dim()), 0.0);
  previous_ = command_;
  low_ = t.action_low();
  high_ = t.action_high();

  command_pub_ = nh_.advertise<std_msgs::Float64MultiArray>("command", 4);
  joint_sub_ = nh_.subscribe("joint_states", 4, &PolicyController::on_joint_state, this,
                             ros::TransportHints().tcpNoDelay());
  if (measured_->base() != nullptr) {
    odom_sub_ = nh_.subscribe("odom", 4, &PolicyController::on_odometry, this,
                              ros::TransportHints().tcpNoDelay());
  }
  enable_srv_ = pnh_.advertiseService("enable", &PolicyController::on_enable, this);
  timer_ = nh_.createSteadyTimer(ros::WallDuration(1.0 / rate_), &PolicyController::on_tick, this);

  updater_.setHardwareID(t.name() + " in " + pnh_.getNamespace());
  updater_.add("controller", [this](diagnostic_updater::DiagnosticStatusWrapper& status) {
    std::lock_guard<std::mutex> lock(mutex_);
    fill_status(health(), status);
  });
  diagnostic_timer_ =
      nh_.createSteadyTimer(ros::WallDuration(updater_.getPeriod()),
                            [this](const ros::SteadyTimerEvent&) { updater_.force_update(); });

  std::string joints;
  for (const envs::ObservedJoint& j : measured_->joints()) joints += " " + j.name;
  const std::string base = measured_->base() == nullptr ? std::string()
                                                        : ", base '" + measured_->base()->name +
                                                              "' from " + odom_sub_.getTopic();
  ROS_INFO(
      "ppos_policy: controller of %s at %.2f Hz: joints%s from %s%s, %d commands on %s; "
      "state_timeout %.3f s, safe command %s, %s",
      t.name().c_str(), rate_, joints.c_str(), joint_sub_.getTopic().c_str(), base.c_str(),
      t.act_dim(), command_pub_.getTopic().c_str(), timeout, safe.c_str(),
      watchdog_->enabled() ? "enabled" : "disabled until ~enable");
}

PolicyController::~PolicyController() {
  diagnostic_timer_.stop();
  timer_.stop();
  // Waits for a callback in progress (a nodelet manager's threads); none starts after.
  joint_sub_.shutdown();
  odom_sub_.shutdown();
  enable_srv_.shutdown();
}

void PolicyController::on_joint_state(const sensor_msgs::JointState::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string error = measured_->set_joints(msg->name, msg->position, msg->velocity);
  if (!error.empty()) {
    const std::string fault = error + " in " + joint_sub_.getTopic();
    if (fault != joint_error_) {
      ROS_ERROR("ppos_policy: %s: the state is not taken, no command comes from it", fault.c_str());
    } else {
      ROS_ERROR_THROTTLE(5.0, "ppos_policy: %s", fault.c_str());
    }
    joint_error_ = fault;
    return;
  }
  if (!joint_error_.empty())
    ROS_INFO("ppos_policy: %s: complete again", joint_sub_.getTopic().c_str());
  joint_error_.clear();
  joints_seen_ = true;
  joints_time_ = steady_seconds();
  state_updated();
}

void PolicyController::on_odometry(const nav_msgs::Odometry::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto& p = msg->pose.pose;
  const double position[3] = {p.position.x, p.position.y, p.position.z};
  const double orientation[4] = {p.orientation.w, p.orientation.x, p.orientation.y,
                                 p.orientation.z};
  const auto& t = msg->twist.twist;
  const double linear[3] = {t.linear.x, t.linear.y, t.linear.z};
  const double angular[3] = {t.angular.x, t.angular.y, t.angular.z};
  measured_->set_base(position, orientation, linear, angular);
  base_seen_ = true;
  base_time_ = steady_seconds();
  state_updated();
}

void PolicyController::state_updated() {
  const bool base = measured_->base() != nullptr;
  if (!joints_seen_ || (base && !base_seen_)) return;
  watchdog_->state_received(base ? std::min(joints_time_, base_time_) : joints_time_);
}

void PolicyController::on_tick(const ros::SteadyTimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double now = steady_seconds();
  bool finite = false;
  if (watchdog_->has_state()) {
    measured_->observe(previous_.data(), obs_.data());
    finite = measured_->finite() && all_finite(obs_);
  }
  const WatchdogDecision d = watchdog_->decide(now, finite);
  if (d.changed) {
    switch (d.state) {
      case WatchdogState::kStale:
        ++holds_;
        ROS_WARN("ppos_policy: holding the %s command: state %.3f s old (state_timeout %.3f s)",
                 to_string(watchdog_->safe_kind()).c_str(), watchdog_->state_age(now),
                 watchdog_->state_timeout());
        break;
      case WatchdogState::kNotFinite:
        ++holds_;
        ROS_WARN("ppos_policy: holding the %s command: the state is not finite",
                 to_string(watchdog_->safe_kind()).c_str());
        break;
      case WatchdogState::kRunning:
        ROS_INFO("ppos_policy: commanding from fresh state");
        break;
      default:
        ROS_INFO("ppos_policy: controller %s", to_string(d.state).c_str());
        break;
    }
  }
  if (d.send == WatchdogDecision::Send::kPolicy) {
    try {
      policy_.act(obs_.data(), static_cast<int>(obs_.size()), command_.data());
      policy_error_.clear();
    } catch (const std::exception& e) {
      // Not expected (the observation is finite): hold the safe command rather than nothing.
      ROS_ERROR_THROTTLE(5.0, "ppos_policy: the policy failed: %s", e.what());
      policy_error_ = e.what();
      publish(watchdog_->safe_command());
      ++safe_commands_;
      return;
    }
    // The bounds again: the policy maps into the checkpoint's, these are the task's.
    for (std::size_t i = 0; i < command_.size(); ++i) {
      command_[i] = std::clamp(command_[i], low_[i], high_[i]);
    }
    publish(command_);
    watchdog_->policy_sent(command_.data());
    ++policy_commands_;
  } else if (d.send == WatchdogDecision::Send::kSafe) {
    publish(watchdog_->safe_command());
    ++safe_commands_;
  }
}

void PolicyController::publish(const std::vector<double>& command) {
  auto msg = boost::make_shared<std_msgs::Float64MultiArray>();
  msg->layout.dim.resize(1);
  msg->layout.dim[0].label = "actuators";
  msg->layout.dim[0].size = static_cast<std::uint32_t>(command.size());
  msg->layout.dim[0].stride = static_cast<std::uint32_t>(command.size());
  msg->data = command;
  command_pub_.publish(msg);
  previous_ = command;  // the observation's previous action, where it has one
}

bool PolicyController::on_enable(std_srvs::SetBool::Request& req,
                                 std_srvs::SetBool::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (req.data && !joint_error_.empty()) {
    res.success = false;
    res.message = "not enabled: " + joint_error_;
    ROS_ERROR("ppos_policy: %s", res.message.c_str());
    return true;
  }
  watchdog_->set_enabled(req.data);
  res.success = true;
  res.message =
      req.data ? (watchdog_->has_state() ? "enabled" : "enabled, waiting for state") : "disabled";
  ROS_INFO("ppos_policy: controller %s", res.message.c_str());
  return true;
}

ControllerHealth PolicyController::health() {
  ControllerHealth h;
  const double now = steady_seconds();
  h.task = measured_->task().name();
  h.node = pnh_.getNamespace();
  h.joint_states = joint_sub_.getTopic();
  h.odometry = measured_->base() ? odom_sub_.getTopic() : "";
  h.command = command_pub_.getTopic();
  h.state = watchdog_->state();
  h.enabled = watchdog_->enabled();
  h.state_age = watchdog_->state_age(now);
  h.state_timeout = watchdog_->state_timeout();
  h.safe = watchdog_->safe_kind();
  h.rate = rate_;
  h.policy_commands = policy_commands_;
  h.safe_commands = safe_commands_;
  h.holds = holds_;
  h.error = !joint_error_.empty() ? joint_error_ : policy_error_;
  return h;
}

}  // namespace ppos::nodes
