#pragma once
/// @file
/// Running mean and variance of a vector-valued stream, and the observation normaliser built
/// on it.

#include <cstdint>

#include "ppos/core/types.hpp"

namespace ppos::core {

/// Mean and (population) variance of everything seen so far, per component.
///
/// Batches and other instances merge with the parallel formula of Chan et al., so the
/// statistics of several streams (for example, several training processes) can be combined
/// exactly.
class RunningMeanStd {
 public:
  RunningMeanStd() = default;
  explicit RunningMeanStd(int dim);

  int dim() const { return static_cast<int>(mean_.size()); }
  double count() const { return count_; }
  const Vector& mean() const { return mean_; }
  const Vector& var() const { return var_; }

  /// Adds a batch, one sample per column: [dim x batch]. Allocates nothing once a batch of
  /// the same dimension has been added.
  void update(const Eigen::Ref<const Matrix>& batch);
  /// Combines another instance's statistics into this one.
  void merge(const RunningMeanStd& other);
  /// Replaces the statistics (checkpoint loading). Throws on size mismatch or negative values.
  void set(double count, const Vector& mean, const Vector& var);

 private:
  void merge_moments(double count, const Vector& mean, const Vector& var);

  double count_ = 0.0;
  Vector mean_;
  Vector var_;
  // Scratch of update() and merge_moments(), [dim] each.
  Vector batch_mean_, batch_var_, delta_, m2_;
};

/// Normalises observations to zero mean and unit variance with running statistics, then
/// clips to [-clip, clip]. While frozen (evaluation), the statistics are not updated.
class ObservationNormalizer {
 public:
  ObservationNormalizer() = default;
  /// enabled = false makes normalize() the identity.
  ObservationNormalizer(int dim, bool enabled, double clip = 10.0, double epsilon = 1e-8);

  bool enabled() const { return enabled_; }
  bool frozen() const { return frozen_; }
  void set_frozen(bool frozen) { frozen_ = frozen; }
  double clip() const { return clip_; }
  /// Added to the variance before the square root.
  double epsilon() const { return epsilon_; }

  /// Adds a raw batch [dim x batch] to the statistics (does nothing when disabled or frozen).
  void update(const Eigen::Ref<const Matrix>& raw);
  /// (raw - mean) / sqrt(var + epsilon), clipped; column by column. Writes into `out`
  /// (resized to raw's shape; no allocation when it has that shape already).
  void normalize(const Matrix& raw, Matrix& out) const;
  /// The same into `out`, which has raw's shape already (a column of a matrix, for example).
  void normalize(const Eigen::Ref<const Matrix>& raw, Eigen::Ref<Matrix> out) const;

  RunningMeanStd& stats() { return stats_; }
  const RunningMeanStd& stats() const { return stats_; }

 private:
  RunningMeanStd stats_;
  bool enabled_ = false;
  bool frozen_ = false;
  double clip_ = 10.0;
  double epsilon_ = 1e-8;
};

}  // namespace ppos::core
