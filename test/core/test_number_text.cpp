#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "ppos/core/number_text.hpp"

using ppos::core::shortest_text;

TEST(NumberText, IsTheShortestTextOfTheSameDouble) {
  EXPECT_EQ(shortest_text(0.3), "0.3");
  EXPECT_EQ(shortest_text(5.0), "5");
  EXPECT_EQ(shortest_text(-0.05), "-0.05");
  EXPECT_EQ(shortest_text(1e-8), "1e-08");
  EXPECT_EQ(shortest_text(3e-4), "3e-04");
  EXPECT_EQ(shortest_text(0.0025), "0.0025");
  EXPECT_EQ(shortest_text(std::numeric_limits<double>::infinity()), "inf");
  // Whatever the double, the text reads back as it, bit for bit.
  std::mt19937_64 bits(7);
  for (int i = 0; i < 10000; ++i) {
    const std::uint64_t b = bits();
    double x;
    std::memcpy(&x, &b, sizeof x);
    if (!std::isfinite(x)) continue;
    EXPECT_EQ(std::strtod(shortest_text(x).c_str(), nullptr), x) << shortest_text(x);
  }
}
