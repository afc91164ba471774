#pragma once
/// @file
/// Elementwise functions over arrays of doubles, vectorised (the standard library's are scalar
/// calls, and tanh was two thirds of an update of the default 2 x 64 tanh networks).

#include <cstddef>

namespace ppos::core {

/// x[i] = tanh(x[i]) for i < n, within 4 ulp of std::tanh (signed zeros, +-inf and NaN as
/// std::tanh). The same input gives the same bits wherever it sits in the array, so a batch
/// and its columns one by one agree exactly.
void tanh_inplace(double* x, std::ptrdiff_t n);

}  // namespace ppos::core
