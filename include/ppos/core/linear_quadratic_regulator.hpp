#pragma once
/// @file
/// A linear-quadratic regulator task whose optimum is known in closed form: the core's
/// learning test and its MuJoCo-free demo.

#include <cstdint>
#include <functional>

#include "ppos/core/ppo_agent.hpp"
#include "ppos/core/rng.hpp"
#include "ppos/core/types.hpp"

namespace ppos::core {

/// A unit point mass on a line (double integrator) pushed by a bounded force:
///   p' = p + dt * v,  v' = v + dt * u,  reward = -(q_pos p^2 + q_vel v^2 + r u^2),
/// observation (p, v), action u in [-action_limit, action_limit]; episodes start at
/// p, v ~ U(-init_range, init_range) and are truncated after `horizon` steps.
class LinearQuadraticRegulator {
 public:
  struct Options {
    double dt = 0.1;
    int horizon = 50;
    double q_pos = 1.0;
    double q_vel = 0.1;
    double r = 0.01;
    double action_limit = 5.0;
    double init_range = 1.0;
  };

  struct Step {
    double reward = 0.0;
    bool truncated = false;
  };

  explicit LinearQuadraticRegulator(std::uint64_t seed)
      : LinearQuadraticRegulator(seed, Options{}) {}
  LinearQuadraticRegulator(std::uint64_t seed, Options options);

  static constexpr int kObsDim = 2;
  static constexpr int kActDim = 1;
  const Options& options() const { return options_; }

  /// Starts an episode; writes the observation [2].
  void reset(double* obs);
  /// Applies u = clamp(action[0]) and writes the next observation [2].
  Step step(const double* action, double* obs);

  /// Expected return of the optimal unconstrained linear feedback from the random start
  /// (finite-horizon Riccati recursion): the best any policy can do on average, up to the
  /// effect of the action bound.
  double optimal_expected_return() const;
  /// Optimal feedback gain at time step t: u = -K_t x, K_t [1 x 2].
  Eigen::RowVector2d optimal_gain(int t) const;

 private:
  Options options_;
  Rng rng_;
  Eigen::Vector2d x_;
  int t_ = 0;
};

/// Called after every update of train_on_lqr() with its statistics and the mean undiscounted
/// return of the training episodes that ended since the previous update (NaN if none).
using LqrProgress = std::function<void(const UpdateStats&, double mean_episode_return)>;

/// Trains `agent` online on agent.num_envs() regulators (env i seeded from agent seed and i)
/// until agent.env_steps() reaches `env_steps`.
void train_on_lqr(PpoAgent& agent, long env_steps, const LqrProgress& progress = {},
                  LinearQuadraticRegulator::Options options = {});

/// Mean undiscounted return of the deterministic policy over `episodes` episodes.
double evaluate_on_lqr(const PpoAgent& agent, int episodes, std::uint64_t seed,
                       LinearQuadraticRegulator::Options options = {});

}  // namespace ppos::core
