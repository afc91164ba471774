#pragma once
/// @file
/// Eigen types shared by the learning core.
///
/// Batches are stored one sample per column: a batch of B observations is an
/// `[obs_dim x B]` column-major matrix, which has the same memory layout as the
/// `[B x obs_dim]` row-major arrays that environments and messages use, so either can be
/// mapped onto the other without a copy.

#include <Eigen/Core>

namespace ppos::core {

using Matrix = Eigen::MatrixXd;  ///< column-major; one sample per column
using Vector = Eigen::VectorXd;
using RowVector = Eigen::RowVectorXd;
using MatrixMap = Eigen::Map<Matrix>;
using ConstMatrixMap = Eigen::Map<const Matrix>;
using VectorMap = Eigen::Map<Vector>;
using ConstVectorMap = Eigen::Map<const Vector>;

}  // namespace ppos::core
