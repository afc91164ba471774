#pragma once
/// @file
/// Reading the learner's configuration from ROS parameters.

#include <ros/node_handle.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "ppos/core/ppo_config.hpp"
#include "ppos/ros/immediate_callback_queue.hpp"

namespace ppos::nodes {

/// Text form of a parameter value as PpoConfig::set() takes it: numbers and booleans as
/// written, lists as comma-separated items ([128, 64] -> "128,64").
std::string param_to_text(const XmlRpc::XmlRpcValue& value);

/// Overrides the fields of `base` with every PpoConfig key found in `nh` (e.g. the trainer's
/// private namespace, loaded from config/<task>.yaml and the launch arguments). Throws
/// std::invalid_argument naming the parameter at fault. Keys in `skip` are left alone.
core::PpoConfig read_ppo_config(const ros::NodeHandle& nh, core::PpoConfig base,
                                const std::set<std::string>& skip = {});

/// Checks the parameter names under the namespace `ns` (e.g. "/ppos_trainer") among `names`
/// (full names, as ros::param::getParamNames() gives them) against `known` (names relative to
/// `ns`; a nested name "a/b" counts as its first part "a"). Throws std::invalid_argument
/// naming every unknown parameter and the closest known key of each, so that a misspelled
/// setting (`learnig_rate`) stops the node instead of being ignored.
void check_known_parameters(const std::string& ns, const std::vector<std::string>& names,
                            const std::set<std::string>& known);

/// Checks, before a run relies on it, that a file can be written at `path`: it is not a
/// directory or another non-regular file, its directory exists (it is created if missing), and a
/// temporary file next to it can be created and removed. Throws std::invalid_argument starting
/// with `what` (e.g. "parameter '/ppos_trainer/checkpoint'") and naming the path.
void check_writable_file(const std::string& path, const std::string& what);

/// On resume, the PpoConfig fields given as parameters (`given`: key -> value as text, as
/// param_to_text() gives it) that differ from the checkpoint's configuration `saved`, one
/// "key: checkpoint V1, parameter V2" entry each. `alpha` is compared as the number it stands
/// for with `obs_dim` observations, and "default" means the checkpoint's; `total_steps` (a new
/// budget may be given) and `num_envs` (the simulator's) are not compared. Throws
/// std::invalid_argument for a value that does not parse.
std::vector<std::string> resume_conflicts(const core::PpoConfig& saved,
                                          const std::map<std::string, std::string>& given,
                                          int obs_dim);

/// Applies the private parameter `lockstep_cpu` (default -1: not pinned): pins the thread
/// that runs `queue`'s callbacks. `queue` is null when the node does not run its lockstep
/// callbacks where they are delivered; a set `lockstep_cpu` is then ignored with a warning.
/// Throws std::invalid_argument naming the parameter for a CPU that is not available.
void apply_lockstep_cpu(const ros::NodeHandle& pnh, ImmediateCallbackQueue* queue);

}  // namespace ppos::nodes
