#include <gtest/gtest.h>

#include <cmath>

#include "ppos/core/mlp.hpp"

using namespace ppos::core;

TEST(Mlp, LayoutAndParameterCount) {
  Mlp net(17, {128, 64}, 6, Activation::kRelu);
  EXPECT_EQ(net.num_layers(), 3);
  EXPECT_EQ(net.num_params(), 17 * 128 + 128 + 128 * 64 + 64 + 64 * 6 + 6);
  EXPECT_EQ(net.weight(1).rows(), 64);
  EXPECT_EQ(net.weight(1).cols(), 128);
  EXPECT_THROW(Mlp(0, {4}, 1, Activation::kRelu), std::invalid_argument);
  EXPECT_THROW(Mlp(3, {0}, 1, Activation::kRelu), std::invalid_argument);
}

TEST(Mlp, OrthogonalInitialisationHasTheRequestedGains) {
  Mlp net(17, {128}, 6, Activation::kRelu);
  Rng rng(3);
  net.init_orthogonal(rng, {std::sqrt(2.0), 0.01});
  // Tall W0 [128 x 17]: orthonormal columns times the gain.
  const Matrix g0 = net.weight(0).transpose() * net.weight(0);
  EXPECT_TRUE(g0.isApprox(2.0 * Matrix::Identity(17, 17), 1e-12));
  // Wide W1 [6 x 128]: orthonormal rows times the gain.
  const Matrix g1 = net.weight(1) * net.weight(1).transpose();
  EXPECT_TRUE(g1.isApprox(1e-4 * Matrix::Identity(6, 6), 1e-12));
  EXPECT_EQ(net.bias(0).norm(), 0.0);
  EXPECT_THROW(net.init_orthogonal(rng, {1.0}), std::invalid_argument);
}

TEST(Mlp, ForwardMatchesAHandComputation) {
  Mlp net(2, {2}, 1, Activation::kRelu);
  // W0 = [[1, -1], [2, 0.5]] (column-major: 1, 2, -1, 0.5), b0 = [0.1, -3], W1 = [1, 2], b1 = 0.5
  net.params() << 1, 2, -1, 0.5, 0.1, -3, 1, 2, 0.5;
  Matrix x(2, 1);
  x << 1.0, 2.0;
  Matrix y;
  MlpCache cache;
  net.forward(x, y, cache);
  // h = relu([1 - 2 + 0.1, 2 + 1 - 3]) = [0, 0]; y = 0.5
  EXPECT_DOUBLE_EQ(y(0, 0), 0.5);
  x << 3.0, 1.0;
  net.forward(x, y, cache);
  // h = relu([2.1, 3.5]) -> y = 2.1 + 7 + 0.5
  EXPECT_DOUBLE_EQ(y(0, 0), 9.6);
}

class MlpGradient : public ::testing::TestWithParam<Activation> {};

TEST_P(MlpGradient, BackwardMatchesFiniteDifferences) {
  Mlp net(5, {7, 4}, 3, GetParam());
  Rng rng(11);
  net.init_orthogonal(rng, {1.3, 1.3, 0.8});
  for (int i = 0; i < net.num_params(); ++i) net.params()(i) += 0.1 * rng.normal();
  Matrix x(5, 9);
  for (int j = 0; j < x.cols(); ++j)
    for (int i = 0; i < x.rows(); ++i) x(i, j) = rng.normal();
  Matrix weights(3, 9);  // loss = sum(weights .* y)
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 3; ++i) weights(i, j) = rng.normal();
  const auto loss = [&](const Mlp& m, const Matrix& input) {
    Matrix y;
    MlpCache c;
    m.forward(input, y, c);
    return (y.array() * weights.array()).sum();
  };
  Matrix y, dx;
  MlpCache cache;
  net.forward(x, y, cache);
  Vector grad;
  net.backward(x, cache, weights, grad, &dx);
  const double h = 1e-6;
  for (int i = 0; i < net.num_params(); ++i) {
    Mlp plus = net, minus = net;
    plus.params()(i) += h;
    minus.params()(i) -= h;
    const double fd = (loss(plus, x) - loss(minus, x)) / (2 * h);
    EXPECT_NEAR(grad(i), fd, 1e-6 * std::max(1.0, std::abs(fd))) << "parameter " << i;
  }
  for (int i = 0; i < x.size(); ++i) {
    Matrix xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const double fd = (loss(net, xp) - loss(net, xm)) / (2 * h);
    EXPECT_NEAR(dx(i), fd, 1e-6 * std::max(1.0, std::abs(fd))) << "input " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Activations, MlpGradient,
                         ::testing::Values(Activation::kRelu, Activation::kTanh));
