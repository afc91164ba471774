#include "ppos/core/linear_quadratic_regulator.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <limits>
#include <vector>

#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/episode_tracker.hpp"

namespace ppos::core {

namespace {
struct Riccati {
  std::vector<Eigen::RowVector2d> gains;  // K_t
  Eigen::Matrix2d p0;                     // cost-to-go matrix at t = 0
};

Riccati solve_riccati(const LinearQuadraticRegulator::Options& o) {
  Eigen::Matrix2d a;
  a << 1.0, o.dt, 0.0, 1.0;
  const Eigen::Vector2d b(0.0, o.dt);
  Eigen::Matrix2d q = Eigen::Matrix2d::Zero();
  q(0, 0) = o.q_pos;
  q(1, 1) = o.q_vel;
  // Cost of step t is x_t' Q x_t + r u_t^2 (state before the step), no terminal cost.
  Riccati out;
  out.gains.resize(o.horizon);
  Eigen::Matrix2d p = Eigen::Matrix2d::Zero();
  for (int t = o.horizon - 1; t >= 0; --t) {
    const double s = o.r + b.dot(p * b);
    const Eigen::RowVector2d k = (b.transpose() * p * a) / s;
    out.gains[t] = k;
    const Eigen::Matrix2d closed = a - b * k;
    p = q + o.r * k.transpose() * k + closed.transpose() * p * closed;
  }
  out.p0 = p;
  return out;
}
}  // namespace

LinearQuadraticRegulator::LinearQuadraticRegulator(std::uint64_t seed, Options options)
    : options_(options), rng_(seed), x_(Eigen::Vector2d::Zero()) {}

void LinearQuadraticRegulator::reset(double* obs) {
  for (int i = 0; i < 2; ++i) x_(i) = options_.init_range * (2.0 * rng_.uniform() - 1.0);
  t_ = 0;
  obs[0] = x_(0);
  obs[1] = x_(1);
}

LinearQuadraticRegulator::Step LinearQuadraticRegulator::step(const double* action, double* obs) {
  const double u = std::clamp(action[0], -options_.action_limit, options_.action_limit);
  Step out;
  out.reward =
      -(options_.q_pos * x_(0) * x_(0) + options_.q_vel * x_(1) * x_(1) + options_.r * u * u);
  x_(0) += options_.dt * x_(1);
  x_(1) += options_.dt * u;
  ++t_;
  out.truncated = t_ >= options_.horizon;
  obs[0] = x_(0);
  obs[1] = x_(1);
  return out;
}

double LinearQuadraticRegulator::optimal_expected_return() const {
  // E[x0' P0 x0] for independent U(-c, c) components = trace(P0) * c^2 / 3.
  const Riccati sol = solve_riccati(options_);
  const double c = options_.init_range;
  return -sol.p0.trace() * c * c / 3.0;
}

Eigen::RowVector2d LinearQuadraticRegulator::optimal_gain(int t) const {
  return solve_riccati(options_).gains.at(static_cast<std::size_t>(t));
}

void train_on_lqr(PpoAgent& agent, long env_steps, const LqrProgress& progress,
                  LinearQuadraticRegulator::Options options) {
  const int n = agent.num_envs();
  std::vector<LinearQuadraticRegulator> envs;
  for (int i = 0; i < n; ++i)
    envs.emplace_back(splitmix64(agent.config().seed * 1000003ULL + i), options);
  Matrix obs(2, n), next_obs(2, n), final_obs(2, n);
  for (int i = 0; i < n; ++i) envs[i].reset(obs.col(i).data());
  agent.reset(0, obs);
  Vector rewards(n), terminated = Vector::Zero(n), truncated(n);
  EpisodeTracker in_progress(n);
  double finished_sum = 0.0;
  int finished = 0;
  while (agent.env_steps() < env_steps) {
    const Matrix& actions = agent.act(0);
    for (int i = 0; i < n; ++i) {
      const auto step = envs[i].step(actions.col(i).data(), next_obs.col(i).data());
      rewards(i) = step.reward;
      truncated(i) = step.truncated ? 1.0 : 0.0;
      in_progress.add(i, step.reward);
      if (step.truncated) {
        final_obs.col(i) = next_obs.col(i);
        envs[i].reset(next_obs.col(i).data());
        finished_sum += in_progress.end(i).episode_return;
        ++finished;
      }
    }
    agent.observe(0, rewards, terminated, truncated, next_obs, final_obs);
    if (agent.ready_to_update()) {
      const UpdateStats stats = agent.update();
      if (progress) {
        progress(stats,
                 finished > 0 ? finished_sum / finished : std::numeric_limits<double>::quiet_NaN());
      }
      finished_sum = 0.0;
      finished = 0;
    }
  }
}

double evaluate_on_lqr(const PpoAgent& agent, int episodes, std::uint64_t seed,
                       LinearQuadraticRegulator::Options options) {
  DeterministicPolicy policy(agent);
  LinearQuadraticRegulator env(seed, options);
  double total = 0.0;
  double obs[2];
  double action[1];
  for (int e = 0; e < episodes; ++e) {
    env.reset(obs);
    for (bool done = false; !done;) {
      policy.act(obs, 2, action);
      const auto step = env.step(action, obs);
      total += step.reward;
      done = step.truncated;
    }
  }
  return total / episodes;
}

}  // namespace ppos::core
