#pragma once
/// @file
/// Deterministic test episodes of a policy on environments of their own (the figure the
/// paper's Table 1 is built from). ROS-free: the learning core and the task suite only.

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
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

/// How the test episodes act.
enum class TestPolicy {
  kDeterministic,  ///< the mean action; every evaluation starts from the same seeded states
  /// Gaussian samples, and every evaluation's initial states drawn afresh from the test
  /// environments' streams: the paper's trainer (Tianshou 0.3 samples in testing too, and its
  /// test_episode() resets the test environments without re-seeding them).
  kStochastic,
};
/// "deterministic" or "stochastic".
std::string to_string(TestPolicy policy);
/// Parses to_string()'s output; throws std::invalid_argument naming the value otherwise.
TestPolicy parse_test_policy(const std::string& text);

/// Thrown by PolicyEvaluator::evaluate() when its `should_stop` said so: the evaluation was
/// abandoned and has no result.
struct EvaluationInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Runs `episodes` episodes at once, one per test environment. Deterministic (the default):
/// every evaluation starts the environments from the same seeded states, so successive
/// evaluations differ only by the policy.
class PolicyEvaluator {
 public:
  /// Test environments of `task`, seeded from `seed` (use a seed distinct from training); with
  /// TestPolicy::kStochastic the action noise comes from a stream of its own, seeded from
  /// `seed` too.
  PolicyEvaluator(const std::string& task, int episodes, int num_threads, std::uint64_t seed,
                  const std::string& model_dir = "", const envs::TaskOptions& options = {},
                  TestPolicy test_policy = TestPolicy::kDeterministic);

  int episodes() const { return pool_->num_envs(); }
  TestPolicy test_policy() const { return test_policy_; }
  const envs::EnvPool& pool() const { return *pool_; }

  /// Plays every test environment's episode to its end with `policy` (its mean actions, or its
  /// samples). `should_stop`, when given, is asked before every step; when it answers true the
  /// evaluation is abandoned with EvaluationInterrupted (a run being stopped need not wait for
  /// it). Throws std::invalid_argument when the policy's dimensions do not match the task.
  EvaluationResult evaluate(core::DeterministicPolicy& policy, const StepObserver& observer = {},
                            const std::function<bool()>& should_stop = {});

 private:
  std::unique_ptr<envs::EnvPool> pool_;
  TestPolicy test_policy_;
  core::Rng rng_;  ///< action noise of kStochastic
  std::vector<double> obs_, actions_;
  envs::StepBatch batch_;
};

}  // namespace ppos::evaluation
