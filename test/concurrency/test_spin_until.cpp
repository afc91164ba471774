// spin_until: the busy-wait that ThreadTeam and EnvPool run before sleeping.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "ppos/concurrency/spin_until.hpp"

using ppos::concurrency::spin_until;

TEST(SpinUntil, ReturnsAtOnceWhenReady) {
  int calls = 0;
  EXPECT_TRUE(spin_until([&] { return ++calls > 0; }, std::chrono::microseconds(0)));
  EXPECT_EQ(calls, 1);
}

TEST(SpinUntil, GivesUpAfterItsBudgetWithTheLastAnswer) {
  int calls = 0;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(spin_until(
      [&] {
        ++calls;
        return false;
      },
      std::chrono::microseconds(2000)));
  // Not a timing assertion on speed: only that it waited out its budget and checked repeatedly.
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::microseconds(2000));
  EXPECT_GE(calls, 64);
}

TEST(SpinUntil, SeesAnotherThreadsStore) {
  std::atomic<bool> flag{false};
  std::thread setter([&] { flag.store(true, std::memory_order_release); });
  // A budget long enough that the setter runs within it on any machine.
  const bool seen =
      spin_until([&] { return flag.load(std::memory_order_acquire); }, std::chrono::seconds(10));
  setter.join();
  EXPECT_TRUE(seen);
}
