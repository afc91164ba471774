#include "ppos/core/gae.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ppos::core {

void compute_gae(const Matrix& rewards, const Matrix& values, const Matrix& next_values,
                 const Matrix& terminated, const Matrix& truncated, double gamma, double lambda,
                 Matrix& advantages, Matrix& returns) {
  const auto same = [&](const Matrix& m) {
    return m.rows() == rewards.rows() && m.cols() == rewards.cols();
  };
  if (!same(values) || !same(next_values) || !same(terminated) || !same(truncated)) {
    throw std::invalid_argument("compute_gae: inputs must all be " +
                                std::to_string(rewards.rows()) + "x" +
                                std::to_string(rewards.cols()));
  }
  const Eigen::Index steps = rewards.rows();
  advantages.resize(steps, rewards.cols());
  for (Eigen::Index i = 0; i < rewards.cols(); ++i) {
    double next_advantage = 0.0;
    for (Eigen::Index t = steps - 1; t >= 0; --t) {
      const double not_terminal = 1.0 - terminated(t, i);
      const double continues = not_terminal * (1.0 - truncated(t, i));
      const double delta = rewards(t, i) + gamma * not_terminal * next_values(t, i) - values(t, i);
      next_advantage = delta + gamma * lambda * continues * next_advantage;
      advantages(t, i) = next_advantage;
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
