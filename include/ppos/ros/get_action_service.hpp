#pragma once
/// @file
/// The answer of a `get_action` service, shared by the trainer and the policy node.

#include <ros/console.h>

#include <exception>

#include "ppos/GetAction.h"
#include "ppos/core/deterministic_policy.hpp"

namespace ppos::nodes {

/// Fills `res` with `policy`'s mean action for the request's observation, or with
/// success = false and the reason (wrong size, NaN/Inf), logged as a throttled ROS_ERROR.
/// Always returns true: a refused observation is a failed response, not a failed call.
inline bool answer_get_action(core::DeterministicPolicy& policy, const GetAction::Request& req,
                              GetAction::Response& res, const char* node_name) {
  try {
    res.action = policy.act(req.observation);
    res.success = true;
  } catch (const std::exception& e) {
    res.action.clear();
    res.success = false;
    res.message = e.what();
    ROS_ERROR_THROTTLE(1.0, "%s: get_action: %s", node_name, e.what());
  }
  return true;
}

}  // namespace ppos::nodes
