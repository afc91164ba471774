#include "ppos/core/gae.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ppos::core {

void compute_gae(const Eigen::Ref<const Vector>& rewards, const Eigen::Ref<const Vector>& values,
                 const Eigen::Ref<const Vector>& next_values,
                 const Eigen::Ref<const Vector>& terminated,
                 const Eigen::Ref<const Vector>& truncated, int num_envs, double gamma,
                 double lambda, Vector& advantages, Vector& returns) {
  const Eigen::Index size = rewards.size();
  if (values.size() != size || next_values.size() != size || terminated.size() != size ||
      truncated.size() != size || num_envs <= 0 || size % num_envs != 0) {
    throw std::invalid_argument("compute_gae: inputs must all have the same size, a multiple of " +
                                std::to_string(num_envs) + " environments (rewards have " +
                                std::to_string(size) + ")");
  }
  const Eigen::Index n = num_envs;
  const Eigen::Index steps = size / n;
  advantages.resize(size);
  for (Eigen::Index i = 0; i < n; ++i) {
    double next_advantage = 0.0;
    for (Eigen::Index t = steps - 1; t >= 0; --t) {
      const Eigen::Index k = t * n + i;
      const double not_terminal = 1.0 - terminated(k);
      const double continues = not_terminal * (1.0 - truncated(k));
      const double delta = rewards(k) + gamma * not_terminal * next_values(k) - values(k);
      next_advantage = delta + gamma * lambda * continues * next_advantage;
      advantages(k) = next_advantage;
    }
  }
  returns = advantages + values;
}

namespace {

/// (x - mean) / std over all of x, std with `ddof` (0: population, 1: sample), unless std is
/// at most 1e-8 (numpy.isclose(std, 0, 1e-2) in Tianshou 0.3: then x is left as it is).
void standardize(Vector& x, int ddof) {
  const Eigen::Index n = x.size();
  if (n <= ddof) return;
  const double mean = x.mean();
  const double std = std::sqrt((x.array() - mean).square().sum() / static_cast<double>(n - ddof));
  if (std <= 1e-8) return;
  x = ((x.array() - mean) / std).matrix();
}

}  // namespace

void compute_batch_targets(const BatchTargetRules& rules, const Eigen::Ref<const Vector>& rewards,
                           const Eigen::Ref<const Vector>& values,
                           const Eigen::Ref<const Vector>& next_values,
                           const Eigen::Ref<const Vector>& terminated,
                           const Eigen::Ref<const Vector>& truncated, int num_envs, double gamma,
                           double lambda, Vector& advantages, Vector& returns) {
  if (!rules.rew_norm && rules.bootstrap_truncated) {
    compute_gae(rewards, values, next_values, terminated, truncated, num_envs, gamma, lambda,
                advantages, returns);
    return;
  }
  Vector scaled = rewards;
  if (rules.rew_norm) standardize(scaled, 0);
  Vector terminal = terminated;
  if (!rules.bootstrap_truncated) terminal = terminal.cwiseMax(truncated);
  compute_gae(scaled, values, next_values, terminal, truncated, num_envs, gamma, lambda, advantages,
              returns);
  if (rules.rew_norm) {
    standardize(returns, 0);
    advantages = returns - values;
    standardize(advantages, 1);
  }
}

void normalize_advantages(Eigen::Ref<Vector> x) {
  if (x.size() == 0) return;
  const double mean = x.mean();
  const double var = (x.array() - mean).square().mean();
  x = (x.array() - mean) / (std::sqrt(var) + 1e-8);
}

}  // namespace ppos::core
