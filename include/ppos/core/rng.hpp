#pragma once
/// @file
/// The core's random number generator: xoshiro256** with its own uniform and normal
/// transforms, so that a seed gives the same numbers on every standard library and the whole
/// state fits in a checkpoint.

#include <array>
#include <cstdint>

namespace ppos::core {

/// SplitMix64 mixing step; used to expand seeds and to derive independent streams.
std::uint64_t splitmix64(std::uint64_t x);

/// A seeded pseudo-random generator (xoshiro256**, period 2^256 - 1).
class Rng {
 public:
  /// Complete generator state, including the second normal of the last Box-Muller pair.
  struct State {
    std::array<std::uint64_t, 4> s{};
    bool has_spare_normal = false;
    double spare_normal = 0.0;
  };

  /// Seeds the state from `seed` through SplitMix64 (any seed, including 0, is valid).
  explicit Rng(std::uint64_t seed = 0);

  std::uint64_t next_u64();
  /// Uniform on [0, 1) with 53 random bits.
  double uniform();
  /// Uniform integer on [0, n); n > 0. Unbiased (rejection sampling).
  std::uint64_t uniform_index(std::uint64_t n);
  /// Standard normal by the Box-Muller transform.
  double normal();

  const State& state() const { return state_; }
  void set_state(const State& state) { state_ = state; }

 private:
  State state_;
};

}  // namespace ppos::core
