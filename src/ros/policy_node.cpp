#include "ppos/ros/policy_node.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "ppos/core/checkpoint.hpp"
#include "ppos/ros/get_action_service.hpp"
#include "ppos/ros/message_conversion.hpp"
#include "ppos/training/stream_driver.hpp"

namespace ppos::nodes {

PolicyNode::PolicyNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  if (!pnh_.getParam("checkpoint", checkpoint_)) {
    throw std::invalid_argument("parameter '" + pnh_.resolveName("checkpoint") + "' is required");
  }
  // Optionally wait for the file: a policy node may be started before its trainer has written it.
  const double wait = pnh_.param("wait_for_checkpoint", 0.0);
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(std::max(0.0, wait));
  // Whether the file exists, without opening it (opening a FIFO would block).
  while (wait > 0.0 && ros::ok() && !std::filesystem::exists(checkpoint_) &&
         ros::WallTime::now() < give_up) {
    ros::WallDuration(0.1).sleep();
  }
  core::LoadedCheckpoint loaded = core::load_checkpoint(checkpoint_);
  policy_ = core::DeterministicPolicy(loaded.agent);
  info_.task = loaded.metadata.count("task") ? loaded.metadata["task"] : "";
  info_.obs_dim = static_cast<std::uint32_t>(loaded.agent.obs_dim());
  info_.act_dim = static_cast<std::uint32_t>(loaded.agent.act_dim());
  info_.action_low.assign(loaded.agent.action_low().data(),
                          loaded.agent.action_low().data() + loaded.agent.act_dim());
  info_.action_high.assign(loaded.agent.action_high().data(),
                           loaded.agent.action_high().data() + loaded.agent.act_dim());
  info_.num_envs = static_cast<std::uint32_t>(loaded.agent.num_envs());
  std::stringstream names(
      loaded.metadata.count("reward_term_names") ? loaded.metadata["reward_term_names"] : "");
  for (std::string item; std::getline(names, item, ',');) info_.reward_term_names.push_back(item);
  info_.mode = "policy";
  info_.success = true;
  ROS_INFO("ppos_policy: serving '%s' (%s, %s, %ld steps of training, obs %u, act %u)",
           checkpoint_.c_str(), info_.task.c_str(),
           core::to_string(loaded.agent.config().method).c_str(), loaded.agent.env_steps(),
           info_.obs_dim, info_.act_dim);

  get_action_srv_ = pnh_.advertiseService("get_action", &PolicyNode::on_get_action, this);
  info_srv_ = pnh_.advertiseService("env_info", &PolicyNode::on_env_info, this);

  const bool controller = pnh_.param("controller", false);
  if (controller && pnh_.param("evaluate", false)) {
    throw std::invalid_argument("parameters '" + pnh_.resolveName("controller") + "' and '" +
                                pnh_.resolveName("evaluate") + "': one mode at a time");
  }
  if (controller) {
    controller_ = std::make_unique<PolicyController>(nh_, pnh_, policy_, info_.task, checkpoint_);
  }
  if (pnh_.param("evaluate", false)) {
    episodes_wanted_ = std::max(1, pnh_.param("episodes", 10));
    shutdown_when_done_ = pnh_.param("shutdown_when_done", true);
    const std::string sim_info =
        nh_.resolveName(pnh_.param<std::string>("sim", "ppos_sim") + "/env_info");
    EnvInfo sim;
    while (ros::ok() && !(ros::service::waitForService(sim_info, ros::Duration(5.0)) &&
                          ros::service::call(sim_info, sim))) {
      ROS_WARN("ppos_policy: waiting for %s", sim_info.c_str());
    }
    if (sim.response.task != info_.task || sim.response.obs_dim != info_.obs_dim ||
        sim.response.act_dim != info_.act_dim) {
      throw std::runtime_error("checkpoint '" + checkpoint_ + "' is for " + info_.task +
                               ", the simulator runs " + sim.response.task);
    }
    in_progress_ = core::EpisodeTracker(static_cast<int>(sim.response.num_envs));
    stream_.set_publisher(sim.response.node);
    action_pub_ = nh_.advertise<EnvAction>("actions", 4);
    evaluation_pub_ = pnh_.advertise<Evaluation>("evaluation", 1, /*latch=*/true);
    obs_sub_ = nh_.subscribe("observations", 16, &PolicyNode::on_observation, this,
                             ros::TransportHints().tcpNoDelay());
    ROS_INFO("ppos_policy: evaluating over %d deterministic episodes", episodes_wanted_);
  }
}

bool PolicyNode::on_get_action(GetAction::Request& req, GetAction::Response& res) {
  return answer_get_action(policy_, req, res, "ppos_policy");
}

bool PolicyNode::on_env_info(EnvInfo::Request&, EnvInfo::Response& res) {
  res = info_;
  return true;
}

void PolicyNode::on_observation(const ros::MessageEvent<const EnvObservation>& event) {
  if (done_) return;
  const training::ObservationView msg =
      to_view(*event.getConstMessage(), event.getPublisherName(), training::steady_ns());
  const std::size_t n = static_cast<std::size_t>(in_progress_.num_envs()), d = info_.obs_dim,
                    a = info_.act_dim;
  const training::StreamMessage kind =
      stream_.classify(msg.publisher, msg.session, msg.step, msg.is_reset);
  if (kind == training::StreamMessage::kForeign) {
    ROS_WARN_THROTTLE(5.0,
                      "ppos_policy: refused an observation published by %s (the simulator is "
                      "%s); %llu refused so far",
                      msg.publisher.c_str(), stream_.publisher().c_str(),
                      static_cast<unsigned long long>(stream_.refused_foreign()));
    return;
  }
  if (kind == training::StreamMessage::kAnswered) {
    // The simulator republishes the step it waits on: when that is a copy of the step answered
    // last that came after the answer went out, the answer was lost (a connection not up yet):
    // send it again, or the evaluation would wait for ever. Other copies are late.
    if (last_answer_ && stream_.resend_wanted(msg.session, msg.step, msg.received_ns)) {
      stream_.answered(msg.session, msg.step, training::steady_ns());
      ROS_WARN_THROTTLE(5.0,
                        "ppos_policy: step %llu republished: its actions were lost, sent again",
                        static_cast<unsigned long long>(msg.step));
      action_pub_.publish(last_answer_);
    }
    return;
  }
  if (msg.observations.size != n * d) {
    ROS_ERROR_THROTTLE(5.0, "ppos_policy: observation message of the wrong size");
    return;
  }
  if (training::starts_stream(kind)) {
    in_progress_.clear();  // a new stream: episodes in progress do not count
  } else if (msg.rewards.size == n && msg.terminated.size == n && msg.truncated.size == n) {
    for (std::size_t i = 0; i < n && !done_; ++i) {
      const int env = static_cast<int>(i);
      in_progress_.add(env, msg.rewards.data[i]);
      if (msg.terminated.data[i] || msg.truncated.data[i]) {
        const core::EpisodeTotals e = in_progress_.end(env);
        returns_.push_back(e.episode_return);
        lengths_.push_back(static_cast<int>(e.length));
        done_ = static_cast<int>(returns_.size()) >= episodes_wanted_;
      }
    }
  }
  stream_.answered(msg.session, msg.step, training::steady_ns());
  if (done_) {
    const Evaluation ev =
        to_message(evaluation::summarize_episodes(returns_, lengths_), 0, 0, 0, ros::Time::now());
    evaluation_pub_.publish(ev);
    ROS_INFO(
        "ppos_policy: %s: mean return %.3f +- %.3f over %zu deterministic episodes (mean length "
        "%.1f)",
        info_.task.c_str(), ev.mean_return, ev.std_return, returns_.size(), ev.mean_length);
    if (shutdown_when_done_) ros::requestShutdown();
    return;
  }
  std::vector<double> actions(n * a);
  try {
    for (std::size_t i = 0; i < n; ++i) {
      policy_.act(msg.observations.data + i * d, static_cast<int>(d), actions.data() + i * a);
    }
  } catch (const std::exception& e) {
    ROS_ERROR("ppos_policy: step %llu: %s", static_cast<unsigned long long>(msg.step), e.what());
    return;
  }
  training::ActionsOut out;
  out.session = msg.session;
  out.step = msg.step;
  out.num_envs = static_cast<int>(n);
  out.act_dim = static_cast<int>(a);
  out.actions = actions.data();
  last_answer_ =
      boost::make_shared<const EnvAction>(to_message(out, event.getConstMessage()->header.stamp));
  action_pub_.publish(last_answer_);
}

}  // namespace ppos::nodes
