#include "ppos/core/running_mean_std.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ppos::core {

RunningMeanStd::RunningMeanStd(int dim) : mean_(Vector::Zero(dim)), var_(Vector::Ones(dim)) {}

void RunningMeanStd::update(const Eigen::Ref<const Matrix>& batch) {
  if (batch.rows() != dim()) {
    throw std::invalid_argument("RunningMeanStd::update: batch has " +
                                std::to_string(batch.rows()) + " rows, expected " +
                                std::to_string(dim()));
  }
  if (batch.cols() == 0) return;
  const double n = static_cast<double>(batch.cols());
  batch_mean_ = batch.rowwise().mean();
  batch_var_ = (batch.colwise() - batch_mean_).array().square().rowwise().mean();
  merge_moments(n, batch_mean_, batch_var_);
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
  delta_ = mean - mean_;
  m2_ = var_ * count_ + var * n + delta_.cwiseProduct(delta_) * (count_ * n / total);
  mean_ += delta_ * (n / total);
  var_ = m2_ / total;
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

void ObservationNormalizer::update(const Eigen::Ref<const Matrix>& raw) {
  if (enabled_ && !frozen_) stats_.update(raw);
}

void ObservationNormalizer::normalize(const Matrix& raw, Matrix& out) const {
  out.resize(raw.rows(), raw.cols());
  normalize(raw, Eigen::Ref<Matrix>(out));
}

void ObservationNormalizer::normalize(const Eigen::Ref<const Matrix>& raw,
                                      Eigen::Ref<Matrix> out) const {
  if (raw.rows() != stats_.dim()) {
    throw std::invalid_argument("ObservationNormalizer: observation has " +
                                std::to_string(raw.rows()) + " values, expected " +
                                std::to_string(stats_.dim()));
  }
  if (out.rows() != raw.rows() || out.cols() != raw.cols()) {
    throw std::invalid_argument("ObservationNormalizer: output is " + std::to_string(out.rows()) +
                                "x" + std::to_string(out.cols()) + ", expected " +
                                std::to_string(raw.rows()) + "x" + std::to_string(raw.cols()));
  }
  if (!enabled_) {
    out = raw;
    return;
  }
  // Row by row, so that 1 / sqrt(var + epsilon) needs no buffer; the same IEEE operations as
  // Eigen's rsqrt() of doubles (a division by a square root) and DeterministicPolicy.
  const Vector& mean = stats_.mean();
  const Vector& var = stats_.var();
  for (Eigen::Index r = 0; r < raw.rows(); ++r) {
    const double inv_std = 1.0 / std::sqrt(var(r) + epsilon_);
    for (Eigen::Index c = 0; c < raw.cols(); ++c) {
      const double x = (raw(r, c) - mean(r)) * inv_std;
      out(r, c) = std::min(std::max(x, -clip_), clip_);
    }
  }
}

}  // namespace ppos::core
