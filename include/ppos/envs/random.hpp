#pragma once

/// @file
/// Seeded random numbers for the tasks' reset noise. The transforms from raw 64-bit words to
/// uniform and normal variates are written out here (not std::uniform_real_distribution /
/// std::normal_distribution) so that a seed reproduces the same episode bit for bit with any
/// standard library.

#include <cmath>
#include <cstdint>
#include <random>

namespace ppos::envs {

/// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mixing function.
/// Used to derive well-separated per-environment seeds from one user seed.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Seed of environment `index` of a pool seeded with `seed`: the (index+1)-th output of a
/// SplitMix64 generator started at `seed`, so neighbouring indices get unrelated streams.
inline std::uint64_t env_seed(std::uint64_t seed, int index) {
  return splitmix64(seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(index));
}

/// Standard normal variate number `index` of the stream `key`, without state: Box-Muller on two
/// SplitMix64 words of (key, index). Used where a draw must not depend on how often a value is
/// read (the observation noise of a step is the same at every reading).
inline double counter_normal(std::uint64_t key, std::uint64_t index) {
  const std::uint64_t base = key + 2 * 0x9E3779B97F4A7C15ULL * index;
  const double u1 = static_cast<double>((splitmix64(base) >> 11) + 1) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(splitmix64(base + 0x9E3779B97F4A7C15ULL) >> 11) * 0x1.0p-53;
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

/// Per-environment random source: std::mt19937_64 (whose output sequence the standard fixes)
/// with explicit uniform and Box-Muller normal transforms.
class TaskRng {
 public:
  explicit TaskRng(std::uint64_t seed = 0) : engine_(seed) {}

  /// Restarts the stream from `seed`.
  void seed(std::uint64_t seed) { engine_.seed(seed); }

  /// One raw 64-bit engine word.
  std::uint64_t word() { return engine_(); }

  /// Uniform on [0, 1): the top 53 bits of one engine word.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform on [low, high).
  double uniform(double low, double high) { return low + (high - low) * uniform01(); }

  /// Standard normal N(0, 1) by the Box-Muller transform; consumes two engine words per call
  /// (the sine branch is discarded so that the stream position depends only on the call count).
  double normal() {
    // u1 in (0, 1] so that log(u1) is finite.
    const double u1 = static_cast<double>((engine_() >> 11) + 1) * 0x1.0p-53;
    const double u2 = uniform01();
    constexpr double kTwoPi = 6.283185307179586476925286766559;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace ppos::envs
