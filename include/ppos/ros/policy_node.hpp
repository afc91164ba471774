#pragma once
/// @file
/// `ppos_policy`: serves a saved policy, and optionally evaluates it on a simulator node or
/// drives a robot with it (controller mode).

#include <ros/ros.h>

#include <memory>
#include <string>
#include <vector>

#include "ppos/EnvAction.h"
#include "ppos/EnvInfo.h"
#include "ppos/EnvObservation.h"
#include "ppos/GetAction.h"
#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/episode_tracker.hpp"
#include "ppos/evaluation/policy_evaluator.hpp"
#include "ppos/ros/policy_controller.hpp"
#include "ppos/training/lockstep_stream.hpp"

namespace ppos::nodes {

/// The policy node. Parameters (private namespace, default in brackets):
/// - `checkpoint` [required]: checkpoint file written by ppos_trainer;
///   `wait_for_checkpoint` [0]: seconds to wait for the file to appear.
/// - `evaluate` [false]: drive the simulator with the deterministic policy for `episodes`
///   [10] episodes, from the simulator in namespace `sim` [ppos_sim] (observations of other
///   publishers are refused); then stop the node if `shutdown_when_done` [true]. An answer
///   lost on the way (the simulator republishes the step) is sent again, as the trainer does.
/// - `controller` [false]: drive a robot (or ppos_sim in robot mode) through its joint states
///   and a joint-group command topic, under a watchdog (PolicyController, whose parameters
///   and topics it documents). Not with `evaluate`.
///
/// Services: `~get_action` (ppos/GetAction), `~env_info`. With evaluate: subscribes
/// `observations`, publishes `actions` and `~evaluation` (ppos/Evaluation, latched). With
/// controller: `~enable` and the controller's topics.
class PolicyNode {
 public:
  /// Loads the checkpoint (throws std::runtime_error naming the file when it cannot).
  PolicyNode(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  bool on_get_action(GetAction::Request& req, GetAction::Response& res);
  bool on_env_info(EnvInfo::Request& req, EnvInfo::Response& res);
  void on_observation(const ros::MessageEvent<const EnvObservation>& event);

  ros::NodeHandle nh_, pnh_;
  core::DeterministicPolicy policy_;
  EnvInfo::Response info_;
  std::string checkpoint_;
  ros::ServiceServer get_action_srv_, info_srv_;

  // Evaluation.
  ros::Subscriber obs_sub_;
  ros::Publisher action_pub_, evaluation_pub_;
  int episodes_wanted_ = 10;
  bool shutdown_when_done_ = true;
  training::LockstepStream stream_;   ///< observations of the simulator's node only
  EnvAction::ConstPtr last_answer_;   ///< sent again when its step is republished after it
  core::EpisodeTracker in_progress_;  ///< per simulator environment
  std::vector<double> returns_;
  std::vector<int> lengths_;
  bool done_ = false;

  std::unique_ptr<PolicyController> controller_;
};

}  // namespace ppos::nodes
