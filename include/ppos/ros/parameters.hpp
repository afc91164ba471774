#pragma once
/// @file
/// Reading the trainer's settings and the learner's configuration from ROS parameters.

#include <ros/node_handle.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "ppos/core/ppo_config.hpp"
#include "ppos/ros/immediate_callback_queue.hpp"
#include "ppos/training/checkpoint_path.hpp"
#include "ppos/training/resume.hpp"
#include "ppos/training/trainer_settings.hpp"

namespace ppos::nodes {

/// Text form of a parameter value as PpoConfig::set() takes it: numbers and booleans as
/// written, lists as comma-separated items ([128, 64] -> "128,64").
std::string param_to_text(const XmlRpc::XmlRpcValue& value);

/// The PpoConfig fields given in `nh`'s namespace (e.g. the trainer's private one, loaded from
/// config/<task>.yaml and the launch arguments), as PpoConfig::set() takes their text.
std::map<std::string, std::string> read_config_parameters(const ros::NodeHandle& nh);

/// The trainer's own settings given in the private namespace of `pnh` (the node's keys of
/// training::TrainerSettings), each checked as it is read: throws std::invalid_argument naming
/// the parameter ("parameter '/ppos_trainer/epochs' must be >= 0, got -1").
training::TrainerSettings read_trainer_settings(const ros::NodeHandle& pnh);

/// The namespaces of the trainer's simulators, resolved in `nh`: `sims`, else `sim`. Throws
/// std::invalid_argument naming the parameters when both are set, `sims` is empty or lists a
/// namespace twice.
std::vector<std::string> simulator_namespaces(const ros::NodeHandle& nh,
                                              const training::TrainerSettings& settings,
                                              const training::SettingNames& names);

/// How the node names its settings in messages: "parameter '/ppos_trainer/KEY'", and "KEY:=VALUE"
/// (the launch argument) for what the user may set.
training::SettingNames parameter_names(const ros::NodeHandle& pnh);

/// Checks the parameter names under the namespace `ns` (e.g. "/ppos_trainer") among `names`
/// (full names, as ros::param::getParamNames() gives them) against `known` (names relative to
/// `ns`; a nested name "a/b" counts as its first part "a"). Throws std::invalid_argument
/// naming every unknown parameter and the closest known key of each, so that a misspelled
/// setting (`learnig_rate`) stops the node instead of being ignored.
void check_known_parameters(const std::string& ns, const std::vector<std::string>& names,
                            const std::set<std::string>& known);

// check_writable_file() and resume_conflicts() are ROS-free: ppos/training/checkpoint_path.hpp
// and ppos/training/resume.hpp.
using training::check_writable_file;
using training::resume_conflicts;

/// The private parameter `lockstep_cpu`: -1 (its default) when unset or negative. Throws
/// std::invalid_argument naming the parameter for a CPU that is not available.
int lockstep_cpu_parameter(const ros::NodeHandle& pnh);

/// Applies `cpu`, the node's lockstep_cpu_parameter() (-1: not pinned): pins the thread that
/// runs `queue`'s callbacks. `queue` is null when the node does not run its lockstep callbacks
/// where they are delivered; a set `lockstep_cpu` is then ignored with a warning naming the
/// parameter of `pnh`.
void apply_lockstep_cpu(const ros::NodeHandle& pnh, int cpu, ImmediateCallbackQueue* queue);

}  // namespace ppos::nodes
