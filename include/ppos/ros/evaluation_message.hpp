#pragma once
/// @file
/// The `Evaluation` message of a set of deterministic test episodes, shared by the trainer
/// (after each epoch) and the policy node (closed-loop evaluation).

#include <ros/time.h>

#include <cstdint>

#include "ppos/Evaluation.h"
#include "ppos/evaluation/policy_evaluator.hpp"

namespace ppos::nodes {

/// `r` as a message stamped now; `epoch` and `env_steps` are left 0 for the caller that has
/// them.
inline Evaluation to_evaluation_message(const evaluation::EvaluationResult& r) {
  Evaluation msg;
  msg.header.stamp = ros::Time::now();
  msg.episodes = static_cast<std::uint32_t>(r.returns.size());
  msg.mean_return = r.mean_return;
  msg.std_return = r.std_return;
  msg.mean_length = r.mean_length;
  msg.returns = r.returns;
  return msg;
}

}  // namespace ppos::nodes
