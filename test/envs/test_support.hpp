#pragma once

// Helpers shared by the envs tests.

#include <cstdint>
#include <random>
#include <vector>

#include "ppos/envs/task.hpp"

namespace ppos::envs::testing_support {

/// Uniform action in [low, high] per entry, from the test's own stream (independent of the envs).
inline std::vector<double> random_action(const Task& task, std::mt19937_64& gen,
                                         double overshoot = 1.0) {
  std::vector<double> a(static_cast<std::size_t>(task.act_dim()));
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double u = static_cast<double>(gen() >> 11) * 0x1.0p-53;
    const double lo = task.action_low()[i], hi = task.action_high()[i];
    const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo) * overshoot;
    a[i] = mid - half + 2.0 * half * u;
  }
  return a;
}

}  // namespace ppos::envs::testing_support
