#pragma once
/// @file
/// Busy-waiting for a condition, for at most a time budget, before a caller falls back to
/// sleeping on a condition variable. Shared by the learner's ThreadTeam and the simulator's
/// EnvPool (standard library only, so that neither layer depends on the other).
///
/// Why spin at all: waking a sleeping thread on a virtual CPU costs tens of microseconds, as
/// much as a minibatch's gradient or a step of several environments, and those jobs follow each
/// other within microseconds while a run is busy.

#include <chrono>

namespace ppos::concurrency {

/// Calls `ready()` until it returns true or `budget` has passed; returns its last value. Checks
/// the clock every 64 calls, with a pause instruction between calls (on x86) so that a
/// hyper-threaded sibling keeps its share of the core.
template <typename Ready>
bool spin_until(Ready ready, std::chrono::microseconds budget) {
  const auto deadline = std::chrono::steady_clock::now() + budget;
  for (;;) {
    for (int i = 0; i < 64; ++i) {
      if (ready()) return true;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    if (std::chrono::steady_clock::now() >= deadline) return ready();
  }
}

}  // namespace ppos::concurrency
