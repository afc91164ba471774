#include "ppos/core/adam.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ppos::core {

Adam::Adam(const std::vector<int>& block_sizes, Options options) : options_(options) {
  for (int n : block_sizes) {
    m_.push_back(Vector::Zero(n));
    v_.push_back(Vector::Zero(n));
  }
}

void Adam::step(const std::vector<Vector*>& params, const std::vector<const Vector*>& grads,
                double learning_rate) {
  if (params.size() != m_.size() || grads.size() != m_.size()) {
    throw std::invalid_argument("Adam::step: " + std::to_string(params.size()) + " parameter and " +
                                std::to_string(grads.size()) + " gradient blocks for " +
                                std::to_string(m_.size()) + " optimiser blocks");
  }
  ++t_;
  const double b1 = options_.beta1;
  const double b2 = options_.beta2;
  const double correction1 = 1.0 - std::pow(b1, static_cast<double>(t_));
  const double correction2 = 1.0 - std::pow(b2, static_cast<double>(t_));
  const double step_size = learning_rate / correction1;
  const double sqrt_correction2 = std::sqrt(correction2);
  for (std::size_t k = 0; k < m_.size(); ++k) {
    const Vector& g = *grads[k];
    Vector& p = *params[k];
    if (g.size() != m_[k].size() || p.size() != m_[k].size()) {
      throw std::invalid_argument("Adam::step: block " + std::to_string(k) + " has " +
                                  std::to_string(p.size()) + " parameters and " +
                                  std::to_string(g.size()) + " gradients, expected " +
                                  std::to_string(m_[k].size()));
    }
    // One pass over the block (three Eigen expressions read and wrote it three times).
    double* pm = m_[k].data();
    double* pv = v_[k].data();
    double* pp = p.data();
    const double* pg = g.data();
    const double one_minus_b1 = 1.0 - b1, one_minus_b2 = 1.0 - b2, eps = options_.epsilon;
    for (Eigen::Index i = 0; i < p.size(); ++i) {
      const double m = b1 * pm[i] + one_minus_b1 * pg[i];
      const double v = b2 * pv[i] + one_minus_b2 * (pg[i] * pg[i]);
      pm[i] = m;
      pv[i] = v;
      // Same arithmetic as PyTorch: denom = sqrt(v) / sqrt(1 - b2^t) + eps.
      pp[i] -= step_size * m / (std::sqrt(v) / sqrt_correction2 + eps);
    }
  }
}

void Adam::set_state(long step_count, std::vector<Vector> m, std::vector<Vector> v) {
  if (m.size() != m_.size() || v.size() != v_.size()) {
    throw std::invalid_argument("Adam::set_state: " + std::to_string(m.size()) +
                                " moment blocks, expected " + std::to_string(m_.size()));
  }
  for (std::size_t k = 0; k < m_.size(); ++k) {
    if (m[k].size() != m_[k].size() || v[k].size() != v_[k].size()) {
      throw std::invalid_argument("Adam::set_state: block " + std::to_string(k) + " has " +
                                  std::to_string(m[k].size()) + " values, expected " +
                                  std::to_string(m_[k].size()));
    }
  }
  t_ = step_count;
  m_ = std::move(m);
  v_ = std::move(v);
}

double global_grad_norm(const std::vector<const Vector*>& grads) {
  double sum = 0.0;
  for (const Vector* g : grads) sum += g->squaredNorm();
  return std::sqrt(sum);
}

double clip_grad_norm(const std::vector<Vector*>& grads, double max_norm) {
  std::vector<const Vector*> view(grads.begin(), grads.end());
  const double norm = global_grad_norm(view);
  if (max_norm > 0.0 && norm > max_norm) {
    // PyTorch's clip_grad_norm_ adds 1e-6 to the norm; kept for parity.
    const double factor = max_norm / (norm + 1e-6);
    for (Vector* g : grads) *g *= factor;
  }
  return norm;
}

double linear_decay(double initial, long done_updates, long total_updates) {
  if (total_updates <= 0) return initial;
  const double fraction =
      1.0 - static_cast<double>(done_updates) / static_cast<double>(total_updates);
  return initial * std::max(0.0, fraction);
}

}  // namespace ppos::core
