#include "ppos/core/gaussian_policy.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ppos::core {

namespace {
constexpr double kLogTwoPi = 1.8378770664093454835606594728112;

void check_shapes(const char* where, const ConstMatrixRef& mean, const ConstMatrixRef& actions,
                  int act_dim) {
  if (mean.rows() != act_dim || actions.rows() != act_dim || mean.cols() != actions.cols()) {
    throw std::invalid_argument(
        std::string("GaussianPolicy::") + where + ": mean is " + std::to_string(mean.rows()) + "x" +
        std::to_string(mean.cols()) + ", actions " + std::to_string(actions.rows()) + "x" +
        std::to_string(actions.cols()) + ", act_dim " + std::to_string(act_dim));
  }
}
}  // namespace

GaussianPolicy::GaussianPolicy(Mlp mean_net, double initial_log_std, Vector mean_bound)
    : mean_net_(std::move(mean_net)),
      log_std_(Vector::Constant(mean_net_.output_size(), initial_log_std)),
      mean_bound_(std::move(mean_bound)) {
  if (mean_bound_.size() != 0 && (mean_bound_.size() != act_dim() ||
                                  !(mean_bound_.array() > 0.0).all() || !mean_bound_.allFinite())) {
    throw std::invalid_argument("GaussianPolicy: the mean bound needs " +
                                std::to_string(act_dim()) + " finite values > 0, got " +
                                std::to_string(mean_bound_.size()));
  }
}

void GaussianPolicy::mean(const Matrix& obs, Matrix& mean, MlpCache& cache) const {
  mean_net_.forward(obs, mean, cache);
  squash(mean);
}

void GaussianPolicy::squash(Eigen::Ref<Matrix> outputs) const {
  if (mean_bound_.size() == 0) return;
  outputs = (outputs.array().tanh().colwise() * mean_bound_.array()).matrix();
}

void GaussianPolicy::squash_backward(const ConstMatrixRef& mean, Eigen::Ref<Matrix> d_mean) const {
  if (mean_bound_.size() == 0) return;
  // d(b tanh z)/dz = b (1 - tanh^2 z) = b - (b tanh z)^2 / b.
  const Eigen::ArrayXXd factor = (-mean.array().square()).colwise() * mean_bound_.array().inverse();
  d_mean = (d_mean.array() * (factor.colwise() + mean_bound_.array())).matrix();
}

void GaussianPolicy::sample(const Matrix& mean, Rng& rng, Matrix& actions,
                            PolicyScratch& scratch) const {
  scratch.std = log_std_.array().exp();
  actions.resize(mean.rows(), mean.cols());
  for (Eigen::Index j = 0; j < mean.cols(); ++j)
    for (Eigen::Index i = 0; i < mean.rows(); ++i)
      actions(i, j) = mean(i, j) + scratch.std(i) * rng.normal();
}

void GaussianPolicy::sample(const Matrix& mean, Rng& rng, Matrix& actions) const {
  PolicyScratch scratch;
  sample(mean, rng, actions, scratch);
}

void GaussianPolicy::log_prob(const ConstMatrixRef& mean, const ConstMatrixRef& actions,
                              Vector& log_prob, PolicyScratch& scratch) const {
  check_shapes("log_prob", mean, actions, act_dim());
  scratch.inv_std = (-log_std_).array().exp();
  const double constant = -log_std_.sum() - 0.5 * act_dim() * kLogTwoPi;
  // z = (a - mu) / std, per column; log_prob = -0.5 |z|^2 + constant.
  scratch.z = (actions - mean).array().colwise() * scratch.inv_std;
  log_prob = (-0.5 * scratch.z.square().colwise().sum()).matrix().transpose();
  log_prob.array() += constant;
}

void GaussianPolicy::log_prob(const ConstMatrixRef& mean, const ConstMatrixRef& actions,
                              Vector& log_prob) const {
  PolicyScratch scratch;
  GaussianPolicy::log_prob(mean, actions, log_prob, scratch);
}

void GaussianPolicy::log_prob_backward(const ConstMatrixRef& mean, const ConstMatrixRef& actions,
                                       const Eigen::Ref<const Vector>& d_log_prob, Matrix& d_mean,
                                       Vector& d_log_std) const {
  check_shapes("log_prob_backward", mean, actions, act_dim());
  const Eigen::ArrayXd inv_var = (-2.0 * log_std_).array().exp();
  const Eigen::ArrayXXd diff = (actions - mean).array();
  // d log_prob / d mu = (a - mu) / std^2;  d log_prob / d log_std = z^2 - 1.
  d_mean = ((diff.colwise() * inv_var).rowwise() * d_log_prob.transpose().array()).matrix();
  const Eigen::ArrayXXd z2 = diff.square().colwise() * inv_var;
  d_log_std = ((z2 - 1.0).rowwise() * d_log_prob.transpose().array()).rowwise().sum().matrix();
}

double GaussianPolicy::entropy() const {
  return log_std_.sum() + 0.5 * act_dim() * (1.0 + kLogTwoPi);
}

}  // namespace ppos::core
