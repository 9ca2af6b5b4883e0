// SPDX-License-Identifier: MIT
#include "pggpm/nn/vector_forward.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pggpm/core/rng.hpp"
#include "pggpm/nn/init.hpp"

namespace pggpm::nn {
namespace {

// net(x) by plain loops in double from the float weights.
std::vector<double> naive_forward(const MLP<float>& net, const std::vector<float>& x) {
  std::vector<double> a(x.begin(), x.end());
  for (int l = 0; l < net.num_layers(); ++l) {
    std::vector<double> z(static_cast<std::size_t>(net.layer(l).output_dim()));
    for (std::size_t i = 0; i < z.size(); ++i) {
      double acc = net.bias(l)[static_cast<Eigen::Index>(i)];
      for (std::size_t k = 0; k < a.size(); ++k)
        acc += static_cast<double>(net.weight(l)(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k))) * a[k];
      switch (net.layer(l).activation()) {
        case Activation::kReLU: z[i] = std::max(acc, 0.0); break;
        case Activation::kTanh: z[i] = std::tanh(acc); break;
        case Activation::kIdentity: z[i] = acc; break;
      }
    }
    a = z;
  }
  return a;
}

// Against the plain loops on shapes that take every path of the kernel: one output (a
// dot product), narrow and several-panel layers (> 128 rows), inputs a ReLU made zero.
void check(const MLPShape& shape, std::uint64_t seed) {
  Pcg64 rng(seed);
  MLP<float> net(shape, 4);
  initialize(net, rng, InitConfig{-1.0});
  VectorForward forward(shape);
  for (int rep = 0; rep < 5; ++rep) {
    std::vector<float> x(static_cast<std::size_t>(shape.sizes.front()));
    for (float& v : x) v = static_cast<float>(rng.uniform(-2.0, 2.0));
    const float* y = forward(net, x.data());
    const std::vector<double> expected = naive_forward(net, x);
    for (std::size_t i = 0; i < expected.size(); ++i)
      EXPECT_NEAR(y[i], expected[i], 1e-5 * (1.0 + std::abs(expected[i]))) << "output " << i << ", rep " << rep;
  }
}

TEST(VectorForward, MatchesPlainLoopsOnEveryKernelPath) {
  check({{3, 400, 300, 1}, Activation::kReLU, Activation::kTanh}, 1);
  check({{8, 64, 64, 2}, Activation::kReLU, Activation::kTanh}, 2);
  check({{5, 7, 3}, Activation::kTanh, Activation::kIdentity}, 3);
  check({{2, 130, 1}, Activation::kReLU, Activation::kIdentity}, 4);
}

// The batched forward()'s output on a one-column batch; and the network's own batch
// output (what backward() uses) stays that of its last forward().
TEST(VectorForward, AgreesWithTheBatchedForwardAndLeavesTheNetworkUntouched) {
  Pcg64 rng(5);
  const MLPShape shape{{3, 40, 30, 2}, Activation::kReLU, Activation::kTanh};
  MLP<float> net(shape, 8);
  initialize(net, rng);
  const Eigen::MatrixXf x = Eigen::MatrixXf::Random(3, 1), other = Eigen::MatrixXf::Random(3, 1);
  const Eigen::MatrixXf batched = net.forward(x);
  const Eigen::VectorXf parameters = net.parameters();
  VectorForward forward(shape);
  const float* y = forward(net, x.data());
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(y[i], batched(i, 0), 1e-6f);
  forward(net, other.data());
  EXPECT_EQ(Eigen::MatrixXf(net.output()), batched);
  EXPECT_EQ(net.parameters(), parameters);
}

}  // namespace
}  // namespace pggpm::nn
