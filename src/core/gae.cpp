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

void normalize_advantages(Eigen::Ref<Vector> x) {
  if (x.size() == 0) return;
  const double mean = x.mean();
  const double var = (x.array() - mean).square().mean();
  x = (x.array() - mean) / (std::sqrt(var) + 1e-8);
}

}  // namespace ppos::core
