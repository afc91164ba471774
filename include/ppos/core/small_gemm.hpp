#pragma once
/// @file
/// The matrix product of the networks' layers, for the small shapes they have (tens of rows,
/// tens of columns): no packing, no zeroing, registers blocked over 12 rows x 4 columns.

#include <cstddef>

namespace ppos::core {

/// C = A * B (+ bias in every column when `bias` is given). Shapes: A [m x k], B [k x n],
/// C [m x n], bias [m].
///
/// A is column-major with leading dimension `lda`; B is read through strides,
/// B(p, j) = b[p * b_row_stride + j * b_col_stride] (a column-major matrix or a transposed
/// one); C is column-major with leading dimension `ldc` and must not overlap A or B.
/// Every element is one chain of multiply-adds over p = 0 .. k-1 in order, started from the
/// bias (or 0): the same inputs give the same bits on every call.
void small_gemm(int m, int n, int k, const double* a, std::ptrdiff_t lda, const double* b,
                std::ptrdiff_t b_row_stride, std::ptrdiff_t b_col_stride, double* c,
                std::ptrdiff_t ldc, const double* bias = nullptr);

}  // namespace ppos::core
