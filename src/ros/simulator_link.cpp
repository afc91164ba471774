#include "ppos/ros/simulator_link.hpp"

#include <stdexcept>

#include "ppos/Reset.h"
#include "ppos/envs/thread_affinity.hpp"
#include "ppos/training/stream_driver.hpp"

namespace ppos::nodes {

SimulatorLink::SimulatorLink(int index, const ros::NodeHandle& nh, const std::string& ns)
    : index_(index),
      nh_(nh),
      ns_(nh.resolveName(ns)),
      info_service_(nh.resolveName(ns + "/env_info")),
      reset_service_(nh.resolveName(ns + "/reset")),
      client_spinner_(1, &client_queue_) {
  client_spinner_.start();
}

SimulatorLink::~SimulatorLink() {
  poll_timer_.stop();
  client_spinner_.stop();
  shutdown();
  if (lockstep_spinner_) lockstep_spinner_->stop();
}

void SimulatorLink::poll_env_info(InfoCallback on_info) {
  auto done = std::make_shared<bool>(false);
  const auto poll = [this, on_info, done] {
    if (*done) return;
    EnvInfo info;
    if (!ros::service::exists(info_service_, false) || !ros::service::call(info_service_, info) ||
        !info.response.success) {
      return;
    }
    if (!on_info(*this, info.response)) return;  // refused: asked again in a second
    *done = true;                                // this thread only
    poll_timer_.stop();
  };
  ros::NodeHandle client(nh_);
  client.setCallbackQueue(&client_queue_);
  client_queue_.addCallback(boost::make_shared<DeferredCall>(poll));  // at once
  poll_timer_ = client.createSteadyTimer(ros::WallDuration(1.0),
                                         [poll](const ros::SteadyTimerEvent&) { poll(); });
}

void SimulatorLink::connect(const EnvInfo::Response& info, MessageCallback on_message,
                            bool own_thread) {
  obs_topic_ = info.observations_topic.empty() ? "observations" : info.observations_topic;
  action_pub_ =
      nh_.advertise<EnvAction>(info.actions_topic.empty() ? "actions" : info.actions_topic, 4);
  ros::SubscribeOptions options;
  // The whole event: its publisher's caller id is checked against the simulator's.
  options.initByFullCallbackType<const ros::MessageEvent<const EnvObservation>&>(
      obs_topic_, 16, [this, on_message](const ros::MessageEvent<const EnvObservation>& event) {
        on_message(*this, event, training::steady_ns());
      });
  options.transport_hints = ros::TransportHints().tcpNoDelay();
  if (own_thread) {
    options.callback_queue = &lockstep_queue_;
    if (!lockstep_spinner_) {  // a second connect() keeps the thread
      lockstep_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &lockstep_queue_);
      lockstep_spinner_->start();
    }
  } else {
    queue_ = std::make_unique<ImmediateCallbackQueue>(nh_.getCallbackQueue());
    options.callback_queue = queue_.get();
  }
  sub_ = nh_.subscribe(options);
}

void SimulatorLink::pin_own_thread(int cpu) {
  if (!own_thread()) {
    throw std::logic_error("SimulatorLink::pin_own_thread: the link of " + ns_ +
                           " has no thread of its own");
  }
  envs::require_available_cpu(cpu);
  // Run by the lockstep thread itself, before the observations queued after it.
  const std::string ns = ns_;
  lockstep_queue_.addCallback(boost::make_shared<DeferredCall>([cpu, ns] {
    try {
      envs::pin_current_thread(cpu);
      ROS_INFO("ppos_trainer: pinned the lockstep thread of simulator %s to CPU %d", ns.c_str(),
               cpu);
    } catch (const std::exception& e) {
      ROS_ERROR("ppos_trainer: could not pin the lockstep thread of simulator %s: %s", ns.c_str(),
                e.what());
    }
  }));
}

void SimulatorLink::request_reset() {
  const std::string service = reset_service_;
  client_queue_.addCallback(boost::make_shared<DeferredCall>([service] {
    Reset reset;
    reset.request.seed = -1;
    if (!ros::service::call(service, reset)) {
      ROS_ERROR("ppos_trainer: the simulator's reset service %s did not answer", service.c_str());
    }
  }));
}

void SimulatorLink::shutdown() {
  sub_.shutdown();
}

SimulatorLinks::SimulatorLinks(const ros::NodeHandle& nh,
                               const std::vector<std::string>& namespaces)
    : answers_(namespaces.size()) {
  for (const std::string& ns : namespaces) {
    links_.push_back(std::make_unique<SimulatorLink>(static_cast<int>(links_.size()), nh, ns));
  }
  for (const auto& link : links_) {
    link->poll_env_info(
        [this](SimulatorLink& sim, const EnvInfo::Response& info) { return answered(sim, info); });
  }
}

bool SimulatorLinks::answered(SimulatorLink& sim, const EnvInfo::Response& info) {
  JoinCallback join;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& answer = answers_[static_cast<std::size_t>(sim.index())];
    if (!answer) answer = std::make_unique<EnvInfo::Response>(info);  // read once set
    join = on_join_;
    if (!join) return true;  // start_joining() takes it
  }
  return join(sim, info);
}

SimulatorLink& SimulatorLinks::wait_for_first() {
  ROS_INFO("ppos_trainer: waiting for the simulator (%s%s)", links_[0]->info_service().c_str(),
           links_.size() > 1 ? " or another listed one" : "");
  for (int tick = 1; ros::ok(); ++tick) {
    ros::WallDuration(0.05).sleep();
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t k = 0; k < links_.size(); ++k) {
      if (answers_[k]) return *links_[k];
    }
    if (tick % 100 == 0)
      ROS_WARN("ppos_trainer: still waiting for %s", links_[0]->info_service().c_str());
  }
  throw std::runtime_error("shut down while waiting for " + links_[0]->info_service());
}

const EnvInfo::Response& SimulatorLinks::info(const SimulatorLink& sim) const {
  return *answers_.at(static_cast<std::size_t>(sim.index()));  // set once, before it is read
}

void SimulatorLinks::start_joining(JoinCallback on_join) {
  std::vector<std::pair<SimulatorLink*, EnvInfo::Response>> earlier;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    on_join_ = on_join;
    for (std::size_t k = 0; k < links_.size(); ++k) {
      if (answers_[k]) earlier.emplace_back(links_[k].get(), *answers_[k]);
    }
  }
  for (auto& [sim, info] : earlier) {
    if (!on_join(*sim, info))
      sim->poll_env_info(
          [this](SimulatorLink& s, const EnvInfo::Response& i) { return answered(s, i); });
  }
}

}  // namespace ppos::nodes
