#include "ppos/core/running_mean_std.hpp"

#include <stdexcept>
#include <string>

namespace ppos::core {

RunningMeanStd::RunningMeanStd(int dim) : mean_(Vector::Zero(dim)), var_(Vector::Ones(dim)) {}

void RunningMeanStd::update(const Matrix& batch) {
  if (batch.rows() != dim()) {
    throw std::invalid_argument("RunningMeanStd::update: batch has " +
                                std::to_string(batch.rows()) + " rows, expected " +
                                std::to_string(dim()));
  }
  if (batch.cols() == 0) return;
  const double n = static_cast<double>(batch.cols());
  const Vector mean = batch.rowwise().mean();
  const Vector var = (batch.colwise() - mean).array().square().rowwise().mean();
  merge_moments(n, mean, var);
}

void RunningMeanStd::merge(const RunningMeanStd& other) {
  if (other.dim() != dim()) {
    throw std::invalid_argument("RunningMeanStd::merge: dimension " + std::to_string(other.dim()) +
                                " does not match " + std::to_string(dim()));
  }
  if (other.count_ > 0) merge_moments(other.count_, other.mean_, other.var_);
}

void RunningMeanStd::merge_moments(double n, const Vector& mean, const Vector& var) {
  if (count_ == 0.0) {
    count_ = n;
    mean_ = mean;
    var_ = var;
    return;
  }
  const double total = count_ + n;
  const Vector delta = mean - mean_;
  const Vector m2 = var_ * count_ + var * n + delta.cwiseProduct(delta) * (count_ * n / total);
  mean_ += delta * (n / total);
  var_ = m2 / total;
  count_ = total;
}

void RunningMeanStd::set(double count, const Vector& mean, const Vector& var) {
  if (mean.size() != dim() || var.size() != dim()) {
    throw std::invalid_argument("RunningMeanStd::set: sizes " + std::to_string(mean.size()) + "/" +
                                std::to_string(var.size()) + " do not match dimension " +
                                std::to_string(dim()));
  }
  if (!(count >= 0.0) || !mean.allFinite() || !var.allFinite() || (var.array() < 0.0).any()) {
    throw std::invalid_argument("RunningMeanStd::set: count, mean or variance is invalid");
  }
  count_ = count;
  mean_ = mean;
  var_ = var;
}

ObservationNormalizer::ObservationNormalizer(int dim, bool enabled, double clip, double epsilon)
    : stats_(dim), enabled_(enabled), clip_(clip), epsilon_(epsilon) {}

void ObservationNormalizer::update(const Matrix& raw) {
  if (enabled_ && !frozen_) stats_.update(raw);
}

void ObservationNormalizer::normalize(const Matrix& raw, Matrix& out) const {
  if (raw.rows() != stats_.dim()) {
    throw std::invalid_argument("ObservationNormalizer: observation has " +
                                std::to_string(raw.rows()) + " values, expected " +
                                std::to_string(stats_.dim()));
  }
  if (!enabled_) {
    out = raw;
    return;
  }
  const Eigen::ArrayXd inv_std = (stats_.var().array() + epsilon_).rsqrt();
  out = ((raw.colwise() - stats_.mean()).array().colwise() * inv_std)
            .cwiseMax(-clip_)
            .cwiseMin(clip_)
            .matrix();
}

}  // namespace ppos::core
