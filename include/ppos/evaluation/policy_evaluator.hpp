#pragma once
/// @file
/// Deterministic test episodes of a policy on environments of their own (the figure the
/// paper's Table 1 is built from). ROS-free: the learning core and the task suite only.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ppos/core/deterministic_policy.hpp"
#include "ppos/envs/env_pool.hpp"

namespace ppos::evaluation {

/// Returns of one evaluation.
struct EvaluationResult {
  std::vector<double> returns;  ///< one per episode, undiscounted
  std::vector<int> lengths;     ///< steps per episode
  double mean_return = 0.0;
  double std_return = 0.0;  ///< population standard deviation over the episodes
  double mean_length = 0.0;
};

/// Mean and population std of `returns`, mean of `lengths` (same number of episodes, >= 1).
EvaluationResult summarize_episodes(std::vector<double> returns, std::vector<int> lengths);

/// Called for every step of test environment 0 during an evaluation: its step index within
/// the episode (0 = the reset observation, no action or reward yet), the task, the
/// observation reached, the action that led to it, its reward, and whether the episode ended
/// there (terminated or truncated). The task's mjData holds the state reached, except on the
/// last step, where the pool has already reset the environment.
using StepObserver =
    std::function<void(int t, const envs::Task& task, const double* obs, const double* action,
                       double reward, bool terminated, bool truncated)>;

/// Runs `episodes` deterministic episodes at once, one per test environment. Every
/// evaluation starts the environments from the same seeded states, so successive evaluations
/// differ only by the policy.
class PolicyEvaluator {
 public:
  /// Test environments of `task`, seeded from `seed` (use a seed distinct from training).
  PolicyEvaluator(const std::string& task, int episodes, int num_threads, std::uint64_t seed,
                  const std::string& model_dir = "", const envs::TaskOptions& options = {});

  int episodes() const { return pool_->num_envs(); }
  const envs::EnvPool& pool() const { return *pool_; }

  /// Plays every test environment's episode to its end with `policy`'s mean actions.
  /// Throws std::invalid_argument when the policy's dimensions do not match the task.
  EvaluationResult evaluate(core::DeterministicPolicy& policy, const StepObserver& observer = {});

 private:
  std::unique_ptr<envs::EnvPool> pool_;
  std::vector<double> obs_, actions_;
  envs::StepBatch batch_;
};

}  // namespace ppos::evaluation
