#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "ppos/core/clip.hpp"

using namespace ppos::core;

namespace {
constexpr double kEps = 0.2;
constexpr double kAlpha = 0.3;
const ClipParams kPpo{ClipMethod::kPpo, kEps, kAlpha};
const ClipParams kPporb{ClipMethod::kPporb, kEps, kAlpha};
const ClipParams kPpos{ClipMethod::kPpos, kEps, kAlpha};
}  // namespace

TEST(Clip, InsideTheRangeEveryMethodIsTheIdentity) {
  for (const ClipParams& p : {kPpo, kPporb, kPpos}) {
    for (double r : {0.81, 0.9, 1.0, 1.1, 1.19}) {
      EXPECT_DOUBLE_EQ(clip_ratio(p, r), r);
      EXPECT_DOUBLE_EQ(clip_ratio_slope(p, r), 1.0);
    }
  }
}

TEST(Clip, PpoValuesAreClampedToTheRange) {
  EXPECT_DOUBLE_EQ(clip_ppo(0.1, kEps), 0.8);
  EXPECT_DOUBLE_EQ(clip_ppo(3.0, kEps), 1.2);
  EXPECT_DOUBLE_EQ(clip_ratio_slope(kPpo, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(clip_ratio_slope(kPpo, 2.0), 0.0);
}

TEST(Clip, PporbValuesAreTheRollbackLines) {
  // -alpha r + (1 + alpha)(1 +- eps)
  EXPECT_NEAR(clip_pporb(1.5, kEps, kAlpha), -0.3 * 1.5 + 1.3 * 1.2, 1e-15);
  EXPECT_NEAR(clip_pporb(0.5, kEps, kAlpha), -0.3 * 0.5 + 1.3 * 0.8, 1e-15);
  EXPECT_DOUBLE_EQ(clip_ratio_slope(kPporb, 1.5), -kAlpha);
  EXPECT_DOUBLE_EQ(clip_ratio_slope(kPporb, 0.5), -kAlpha);
  // Unbounded: the line keeps falling.
  EXPECT_LT(clip_pporb(100.0, kEps, kAlpha), -25.0);
}

TEST(Clip, PposValuesFollowTheContinuousForm) {
  // 1 + eps + alpha tanh(eps) - alpha tanh(r - 1) and its mirror.
  EXPECT_NEAR(clip_ppos(1.5, kEps, kAlpha), 1.2 + 0.3 * std::tanh(0.2) - 0.3 * std::tanh(0.5),
              1e-15);
  EXPECT_NEAR(clip_ppos(0.5, kEps, kAlpha), 0.8 - 0.3 * std::tanh(0.2) - 0.3 * std::tanh(-0.5),
              1e-15);
  // The misprinted form would give 0.68 at r = 1 + eps; the continuous one gives 1.2.
  EXPECT_NEAR(clip_ppos(1.2, kEps, kAlpha), 1.2, 1e-15);
}

TEST(Clip, AllMethodsAreContinuousAtBothEdges) {
  const double h = 1e-9;
  for (const ClipParams& p : {kPpo, kPporb, kPpos}) {
    for (double edge : {1.0 - kEps, 1.0 + kEps}) {
      EXPECT_NEAR(clip_ratio(p, edge - h), clip_ratio(p, edge + h), 1e-8) << to_string(p.method);
      EXPECT_NEAR(clip_ratio(p, edge), edge, 1e-15) << to_string(p.method);
    }
  }
}

TEST(Clip, PposSlopeJustOutsideEachEdgeIsMinusAlphaSech2) {
  for (double r : {1.0 + kEps + 1e-6, 1.0 - kEps - 1e-6}) {
    const double t = std::tanh(r - 1.0);
    const double expected = -kAlpha * (1.0 - t * t);
    EXPECT_NEAR(clip_ratio_slope(kPpos, r), expected, 1e-12);
    // Close to -alpha (a rollback) just outside, since tanh(0.2)^2 is small.
    EXPECT_NEAR(clip_ratio_slope(kPpos, r), -kAlpha, 0.015);
    // Agrees with a finite difference taken outside the range.
    const double h = 1e-7;
    const double step = r > 1.0 ? h : -h;
    const double fd = (clip_ratio(kPpos, r + step) - clip_ratio(kPpos, r)) / step;
    EXPECT_NEAR(clip_ratio_slope(kPpos, r), fd, 1e-6);
  }
}

TEST(Clip, PposSlopeDecaysToZeroAndValueStaysBounded) {
  EXPECT_NEAR(clip_ratio_slope(kPpos, 20.0), 0.0, 1e-12);
  const double upper_limit = 1.0 + kEps + kAlpha * std::tanh(kEps) - kAlpha;
  EXPECT_NEAR(clip_ppos(1e6, kEps, kAlpha), upper_limit, 1e-12);
  // Monotonically decreasing towards the limit, never below it.
  double previous = clip_ppos(1.2, kEps, kAlpha);
  for (double r = 1.3; r < 10.0; r += 0.5) {  // tanh saturates to 1 in double near 19
    const double f = clip_ppos(r, kEps, kAlpha);
    EXPECT_LT(f, previous);
    EXPECT_GT(f, upper_limit);
    previous = f;
  }
  // Lower side: ratios are positive, so the value at r -> 0 is the bound.
  EXPECT_NEAR(clip_ppos(0.0, kEps, kAlpha), 0.8 - 0.3 * std::tanh(0.2) + 0.3 * std::tanh(1.0),
              1e-15);
}

TEST(Surrogate, TakesTheSmallerTermAndItsSlope) {
  // Positive advantage above the range: PPO is flat, PPORB/PPOS pull r back.
  EXPECT_DOUBLE_EQ(surrogate(kPpo, 1.5, 2.0), 1.2 * 2.0);
  EXPECT_DOUBLE_EQ(surrogate_slope(kPpo, 1.5, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(surrogate_slope(kPporb, 1.5, 2.0), -kAlpha * 2.0);
  EXPECT_LT(surrogate_slope(kPpos, 1.5, 2.0), 0.0);
  // Positive advantage below the range: r*A is smaller, the gradient is A for every method.
  for (const ClipParams& p : {kPpo, kPporb, kPpos}) {
    EXPECT_DOUBLE_EQ(surrogate(p, 0.5, 2.0), 1.0);
    EXPECT_DOUBLE_EQ(surrogate_slope(p, 0.5, 2.0), 2.0);
  }
  // Negative advantage above the range: r*A is smaller, slope A.
  for (const ClipParams& p : {kPpo, kPporb, kPpos}) {
    EXPECT_DOUBLE_EQ(surrogate(p, 1.5, -1.0), -1.5);
    EXPECT_DOUBLE_EQ(surrogate_slope(p, 1.5, -1.0), -1.0);
  }
  // Negative advantage below the range: F(r)*A is smaller; rollback pushes r back up.
  EXPECT_DOUBLE_EQ(surrogate_slope(kPpo, 0.5, -1.0), 0.0);
  EXPECT_DOUBLE_EQ(surrogate_slope(kPporb, 0.5, -1.0), kAlpha);
  EXPECT_GT(surrogate_slope(kPpos, 0.5, -1.0), 0.0);
}

TEST(Surrogate, SlopeMatchesFiniteDifferencesAwayFromKinks) {
  const double h = 1e-7;
  for (const ClipParams& p : {kPpo, kPporb, kPpos}) {
    for (double a : {-1.3, 0.7}) {
      for (double r : {0.3, 0.7, 0.95, 1.05, 1.4, 2.5}) {
        const double fd = (surrogate(p, r + h, a) - surrogate(p, r - h, a)) / (2 * h);
        EXPECT_NEAR(surrogate_slope(p, r, a), fd, 1e-6) << to_string(p.method) << " r=" << r;
      }
    }
  }
}

TEST(Alpha, AutoRuleReproducesTheTableTwoValues) {
  EXPECT_NEAR(alpha_auto(376), 0.0549, 5e-4);
  EXPECT_NEAR(alpha_auto(111), 0.196, 5e-4);
  EXPECT_NEAR(alpha_auto(17), 0.307, 5e-4);
  EXPECT_NEAR(alpha_auto(11), 0.316, 5e-4);
  EXPECT_NEAR(alpha_auto(8), 0.321, 5e-4);
  EXPECT_DOUBLE_EQ(alpha_auto(0), 0.3333);
}

TEST(Alpha, ParsesNumbersAndAutoAndRejectsTheRest) {
  EXPECT_DOUBLE_EQ(parse_alpha("0.05", 376), 0.05);
  EXPECT_DOUBLE_EQ(parse_alpha("auto", 17), alpha_auto(17));
  EXPECT_THROW(parse_alpha("fast", 17), std::invalid_argument);
  EXPECT_THROW(parse_alpha("0.3x", 17), std::invalid_argument);
  EXPECT_THROW(parse_alpha("nan", 17), std::invalid_argument);
  EXPECT_EQ(parse_clip_method("PPOS"), ClipMethod::kPpos);
  EXPECT_EQ(parse_clip_method("pporb"), ClipMethod::kPporb);
  EXPECT_THROW(parse_clip_method("trpo"), std::invalid_argument);
}
