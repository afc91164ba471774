#include "ppos/core/small_gemm.hpp"

#include <cstdint>
#include <cstring>

// GCC's vector extensions (see vector_math.cpp): AVX2 registers with -march=x86-64-v3.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace ppos::core {

namespace {

typedef double Double4 __attribute__((vector_size(32)));

inline Double4 load4(const double* p) {
  Double4 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline void store4(double* p, Double4 v) {
  std::memcpy(p, &v, sizeof(v));
}
inline Double4 broadcast(double x) {
  return Double4{x, x, x, x};
}

struct Operands {
  int k;
  const double* a;
  std::ptrdiff_t lda;
  const double* b;
  std::ptrdiff_t b_rs, b_cs;
  double* c;
  std::ptrdiff_t ldc;
  const double* bias;
};

// Rows i0 .. i0 + 4V - 1, columns j0 .. j0 + N - 1, in V x N vector accumulators.
template <int V, int N>
inline void vector_block(const Operands& o, int i0, int j0) {
  Double4 acc[V][N];
  for (int v = 0; v < V; ++v) {
    const Double4 init = o.bias != nullptr ? load4(o.bias + i0 + 4 * v) : Double4{};
    for (int j = 0; j < N; ++j) acc[v][j] = init;
  }
  const double* b = o.b + j0 * o.b_cs;
  const double* a = o.a + i0;
  for (int p = 0; p < o.k; ++p) {
    Double4 av[V];
    for (int v = 0; v < V; ++v) av[v] = load4(a + p * o.lda + 4 * v);
    for (int j = 0; j < N; ++j) {
      const Double4 bj = broadcast(b[p * o.b_rs + j * o.b_cs]);
      for (int v = 0; v < V; ++v) acc[v][j] += av[v] * bj;
    }
  }
  for (int j = 0; j < N; ++j)
    for (int v = 0; v < V; ++v) store4(o.c + i0 + 4 * v + (j0 + j) * o.ldc, acc[v][j]);
}

// One row i, columns j0 .. j0 + N - 1 (the rows below a multiple of 4).
template <int N>
inline void scalar_row(const Operands& o, int i, int j0) {
  double acc[N];
  for (int j = 0; j < N; ++j) acc[j] = o.bias != nullptr ? o.bias[i] : 0.0;
  const double* b = o.b + j0 * o.b_cs;
  for (int p = 0; p < o.k; ++p) {
    const double av = o.a[i + p * o.lda];
    for (int j = 0; j < N; ++j) acc[j] += av * b[p * o.b_rs + j * o.b_cs];
  }
  for (int j = 0; j < N; ++j) o.c[i + (j0 + j) * o.ldc] = acc[j];
}

template <int N>
inline void column_block(const Operands& o, int m, int j0) {
  int i = 0;
  for (; i + 12 <= m; i += 12) vector_block<3, N>(o, i, j0);
  for (; i + 8 <= m; i += 8) vector_block<2, N>(o, i, j0);
  for (; i + 4 <= m; i += 4) vector_block<1, N>(o, i, j0);
  for (; i < m; ++i) scalar_row<N>(o, i, j0);
}

}  // namespace

void small_gemm(int m, int n, int k, const double* a, std::ptrdiff_t lda, const double* b,
                std::ptrdiff_t b_row_stride, std::ptrdiff_t b_col_stride, double* c,
                std::ptrdiff_t ldc, const double* bias) {
  const Operands o{k, a, lda, b, b_row_stride, b_col_stride, c, ldc, bias};
  int j = 0;
  for (; j + 4 <= n; j += 4) column_block<4>(o, m, j);
  for (; j < n; ++j) column_block<1>(o, m, j);
}

}  // namespace ppos::core
