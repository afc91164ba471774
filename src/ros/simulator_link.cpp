#include "ppos/ros/simulator_link.hpp"

#include "ppos/Reset.h"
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
    *done = true;  // this thread only
    poll_timer_.stop();
    on_info(*this, info.response);
  };
  ros::NodeHandle client(nh_);
  client.setCallbackQueue(&client_queue_);
  client_queue_.addCallback(boost::make_shared<DeferredCall>(poll));  // at once
  poll_timer_ = client.createSteadyTimer(ros::WallDuration(1.0),
                                         [poll](const ros::SteadyTimerEvent&) { poll(); });
}

void SimulatorLink::connect(const EnvInfo::Response& info, MessageCallback on_message) {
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
  queue_ = std::make_unique<ImmediateCallbackQueue>(nh_.getCallbackQueue());
  options.callback_queue = queue_.get();
  sub_ = nh_.subscribe(options);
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

}  // namespace ppos::nodes
