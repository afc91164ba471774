#include "ppos/core/vector_math.hpp"

#include <cstdint>
#include <cstring>

// GCC's vector extensions: 4 doubles, lowered to AVX2 with the project's -march=x86-64-v3 and to
// pairs of SSE2 registers on plain x86-64 (which is what -Wpsabi warns about; these functions
// are internal, so the ABI of passing vectors does not matter).
#pragma GCC diagnostic ignored "-Wpsabi"

namespace ppos::core {

namespace {

typedef double Double4 __attribute__((vector_size(32)));
typedef std::int64_t Int4 __attribute__((vector_size(32)));

// tanh(x) = sign(x) * E / (E + 2) with E = expm1(2 |x|), which has no cancellation for small
// |x|. expm1(y) = 2^k (expm1(r) + 1) - 1 with y = k ln2 + r, |r| <= ln2 / 2 (ln2 split in a
// high part exact in 32 bits and a low part, so that k ln2_hi is exact), and expm1(r) from
// its Taylor series to r^13 (truncation below 2^-56 relative). |x| is capped at 20, where
// tanh rounds to 1 and 2^k stays a normal number.
inline Double4 tanh4(Double4 x) {
  constexpr std::int64_t kSign = INT64_MIN;
  const Int4 sign = (Int4)x & kSign;
  Double4 a = (Double4)((Int4)x & ~kSign);
  a = a > 20.0 ? Double4{} + 20.0 : a;  // NaN compares false and goes through
  const Double4 y = a + a;
  constexpr double kShift = 0x1.8p52;  // adding it rounds to an integer held in the low bits
  const Double4 shifted = y * 1.4426950408889634074 + kShift;
  const Double4 k = shifted - kShift;
  const Double4 r = (y - k * 6.93147180369123816490e-01) - k * 1.90821492927058770002e-10;
  Double4 p = r * (1.0 / 6227020800.0) + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  const Double4 expm1_r = r + (r * r) * p;
  const Int4 k_int = (Int4)shifted - (Int4)(Double4{} + kShift);
  const Double4 two_k = (Double4)((k_int + 1023) << 52);
  const Double4 e = two_k * expm1_r + (two_k - 1.0);
  const Double4 t = e / (e + 2.0);
  return (Double4)((Int4)t | sign);
}

}  // namespace

void tanh_inplace(double* x, std::ptrdiff_t n) {
  std::ptrdiff_t i = 0;
  for (; i + 4 <= n; i += 4) {
    Double4 v;
    std::memcpy(&v, x + i, sizeof(v));
    v = tanh4(v);
    std::memcpy(x + i, &v, sizeof(v));
  }
  if (i < n) {  // the tail through the same arithmetic, padded with zeros
    const std::size_t bytes = static_cast<std::size_t>(n - i) * sizeof(double);
    Double4 v{};
    std::memcpy(&v, x + i, bytes);
    v = tanh4(v);
    std::memcpy(x + i, &v, bytes);
  }
}

}  // namespace ppos::core
