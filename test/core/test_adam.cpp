#include <gtest/gtest.h>

#include <cmath>

#include "ppos/core/adam.hpp"

using namespace ppos::core;

// p0 = 1, gradients 1, -2, 0.5, lr 0.1, betas (0.9, 0.999), eps 1e-8. By hand:
//   t=1: m = 0.1,    v = 0.001,    p = 1 - 0.1 * 1 / (1 + 1e-8)          = 0.900000001
//   t=2: m = -0.11,  v = 0.004999, mhat = -0.11/0.19, vhat = 0.004999/0.001999
//        p = 0.900000001 + 0.1 * 0.5789474 / 1.5813758                   = 0.93661035347
//   t=3: m = -0.049, v = 0.005244001                                      -> 0.95027941967
TEST(Adam, MatchesAHandComputedSequence) {
  Adam adam({1});
  Vector p(1), g(1);
  p << 1.0;
  const double expected_p[] = {0.900000001, 0.9366103534720749, 0.9502794196738216};
  const double expected_m[] = {0.1, -0.11, -0.049};
  const double expected_v[] = {0.001, 0.004999, 0.005244001};
  const double grads[] = {1.0, -2.0, 0.5};
  for (int t = 0; t < 3; ++t) {
    g << grads[t];
    adam.step({&p}, {&g}, 0.1);
    EXPECT_NEAR(p(0), expected_p[t], 1e-14) << "step " << t + 1;
    EXPECT_NEAR(adam.first_moments()[0](0), expected_m[t], 1e-15);
    EXPECT_NEAR(adam.second_moments()[0](0), expected_v[t], 1e-15);
  }
  EXPECT_EQ(adam.step_count(), 3);
}

TEST(Adam, BlocksAreIndependentAndSizesChecked) {
  Adam adam({2, 1});
  Vector a = Vector::Zero(2), b = Vector::Zero(1), ga(2), gb(1);
  ga << 1.0, -1.0;
  gb << 3.0;
  adam.step({&a, &b}, {&ga, &gb}, 0.01);
  // First Adam step moves each coordinate by lr * sign(g).
  EXPECT_NEAR(a(0), -0.01, 1e-9);
  EXPECT_NEAR(a(1), 0.01, 1e-9);
  EXPECT_NEAR(b(0), -0.01, 1e-9);
  Vector wrong(3);
  EXPECT_THROW(adam.step({&a, &b}, {&ga, &wrong}, 0.01), std::invalid_argument);
  EXPECT_THROW(adam.step({&a}, {&ga}, 0.01), std::invalid_argument);
}

TEST(GradClip, ScalesTheGlobalNormDownOnly) {
  Vector a(2), b(1);
  a << 3.0, 0.0;
  b << 4.0;
  EXPECT_DOUBLE_EQ(clip_grad_norm({&a, &b}, 10.0), 5.0);
  EXPECT_DOUBLE_EQ(a(0), 3.0);
  EXPECT_DOUBLE_EQ(clip_grad_norm({&a, &b}, 0.5), 5.0);
  EXPECT_NEAR(std::sqrt(a.squaredNorm() + b.squaredNorm()), 0.5, 1e-6);
  EXPECT_NEAR(a(0) / b(0), 0.75, 1e-12);
  a << 30.0, 0.0;
  EXPECT_DOUBLE_EQ(clip_grad_norm({&a}, 0.0), 30.0);  // disabled
  EXPECT_DOUBLE_EQ(a(0), 30.0);
}

TEST(LearningRate, DecaysLinearlyToZero) {
  EXPECT_DOUBLE_EQ(linear_decay(3e-4, 0, 100), 3e-4);
  EXPECT_DOUBLE_EQ(linear_decay(3e-4, 25, 100), 3e-4 * 0.75);
  EXPECT_DOUBLE_EQ(linear_decay(3e-4, 100, 100), 0.0);
  EXPECT_DOUBLE_EQ(linear_decay(3e-4, 150, 100), 0.0);
  EXPECT_DOUBLE_EQ(linear_decay(3e-4, 10, 0), 3e-4);
}
