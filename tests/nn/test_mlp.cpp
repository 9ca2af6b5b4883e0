// SPDX-License-Identifier: MIT
#include "pggpm/nn/mlp.hpp"

#include <gtest/gtest.h>

#include "gradient_check.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/nn/init.hpp"

namespace pggpm::nn {
namespace {

using Md = Eigen::MatrixXd;
using Vd = Eigen::VectorXd;

Md random_matrix(Pcg64& rng, Eigen::Index r, Eigen::Index c, double scale = 1.0) {
  Md m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = rng.uniform(-scale, scale);
  return m;
}

// L(θ, x) = Σ R ⊙ net(x): ∂L/∂output = R.
double loss(MLP<double>& net, const Md& x, const Md& r) { return (net.forward(x).array() * r.array()).sum(); }

void check_gradients(const MLPShape& shape, int batch, std::uint64_t seed) {
  Pcg64 rng(seed);
  MLP<double> net(shape, batch + 3);
  initialize(net, rng, InitConfig{-1.0});
  // Larger last-layer weights than the init so every path matters.
  net.parameters() += random_matrix(rng, net.parameter_count(), 1, 0.3);
  const Md x = random_matrix(rng, net.input_dim(), batch, 2.0);
  const Md r = random_matrix(rng, net.output_dim(), batch);

  net.zero_gradient();
  net.forward(x);
  Md dx(net.input_dim(), batch);
  net.backward(r, dx);
  const Vd analytic = net.gradient();

  const Vd numeric = test::central_differences(net.parameters(), [&] { return loss(net, x, r); });
  EXPECT_LT(test::relative_error(analytic, numeric), 1e-6) << "parameters";

  Md xp = x;
  const Vd numeric_dx = test::central_differences(xp, [&] { return loss(net, xp, r); });
  EXPECT_LT(test::relative_error(dx.reshaped(), numeric_dx), 1e-6) << "input";
}

TEST(MLPGradient, SingleLayerIdentity) {
  check_gradients({{4, 3}, Activation::kIdentity, Activation::kIdentity}, 5, 1);
}
TEST(MLPGradient, SingleLayerReLU) { check_gradients({{4, 6}, Activation::kReLU, Activation::kReLU}, 5, 2); }
TEST(MLPGradient, SingleLayerTanh) { check_gradients({{4, 3}, Activation::kTanh, Activation::kTanh}, 5, 3); }
TEST(MLPGradient, ReLUNetworkLinearOutput) {
  check_gradients({{5, 16, 12, 2}, Activation::kReLU, Activation::kIdentity}, 7, 4);
}
TEST(MLPGradient, ReLUNetworkTanhOutput) {
  check_gradients({{3, 20, 10, 1}, Activation::kReLU, Activation::kTanh}, 9, 5);
}
TEST(MLPGradient, TanhNetwork) { check_gradients({{3, 8, 8, 3}, Activation::kTanh, Activation::kIdentity}, 1, 6); }
// Big enough that the products go through the blocked GEMM path (rows, cols > 1).
TEST(MLPGradient, WideBatch) { check_gradients({{3, 40, 30, 2}, Activation::kReLU, Activation::kIdentity}, 33, 7); }

TEST(MLP, ForwardMatchesNaiveLoops) {
  Pcg64 rng(11);
  MLP<double> net({{3, 5, 4, 2}, Activation::kReLU, Activation::kTanh}, 8);
  initialize(net, rng, InitConfig{-1.0});
  const Md x = random_matrix(rng, 3, 6);
  const Md y = net.forward(x);
  for (int s = 0; s < 6; ++s) {
    Vd a = x.col(s);
    for (int l = 0; l < net.num_layers(); ++l) {
      Vd z(net.layer(l).output_dim());
      for (int i = 0; i < z.size(); ++i) {
        double acc = net.bias(l)[i];
        for (int k = 0; k < a.size(); ++k) acc += net.weight(l)(i, k) * a[k];
        z[i] = (l + 1 == net.num_layers()) ? std::tanh(acc) : std::max(acc, 0.0);
      }
      a = z;
    }
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(y(i, s), a[i], 1e-14);
  }
}

TEST(MLP, FlatLayout) {
  MLP<float> net({{3, 4, 2}, Activation::kReLU, Activation::kIdentity}, 1);
  EXPECT_EQ(net.parameter_count(), 3 * 4 + 4 + 4 * 2 + 2);
  net.parameters().setLinSpaced(net.parameter_count(), 0, static_cast<float>(net.parameter_count() - 1));
  EXPECT_EQ(net.weight(0)(1, 0), 1.0f);  // column-major W first
  EXPECT_EQ(net.weight(0)(0, 1), 4.0f);
  EXPECT_EQ(net.bias(0)(0), 12.0f);       // then b
  EXPECT_EQ(net.weight(1)(0, 0), 16.0f);  // then the next layer
  EXPECT_EQ(net.bias(1)(1), 25.0f);
}

TEST(MLP, InitBounds) {
  Pcg64 rng(3);
  MLP<float> net({{3, 400, 300, 1}, Activation::kReLU, Activation::kTanh}, 1);
  initialize(net, rng);
  EXPECT_LE(net.weight(0).cwiseAbs().maxCoeff(), 1 / std::sqrt(3.0f));
  EXPECT_GT(net.weight(0).cwiseAbs().maxCoeff(), 0.9f / std::sqrt(3.0f));
  EXPECT_LE(net.weight(1).cwiseAbs().maxCoeff(), 1 / std::sqrt(400.0f));
  EXPECT_GT(net.weight(1).cwiseAbs().maxCoeff(), 0.9f / std::sqrt(400.0f));
  EXPECT_LE(net.weight(2).cwiseAbs().maxCoeff(), 3e-3f);
  EXPECT_LE(net.bias(2).cwiseAbs().maxCoeff(), 3e-3f);
  EXPECT_GT(net.weight(2).cwiseAbs().maxCoeff(), 2.5e-3f);
  // Mean and variance of U(-b, b): 0 and b²/3.
  const float b = 1 / std::sqrt(400.0f);
  const auto w = net.weight(1).array();
  EXPECT_NEAR(w.mean(), 0.0f, 0.01f * b);
  EXPECT_NEAR((w.square()).mean(), b * b / 3, 0.02f * b * b);
  Pcg64 rng2(3);
  MLP<float> again({{3, 400, 300, 1}, Activation::kReLU, Activation::kTanh}, 1);
  initialize(again, rng2);
  EXPECT_EQ(net.parameters(), again.parameters());
}

TEST(MLP, SoftUpdate) {
  MLP<double> a({{2, 3, 1}}, 1), b({{2, 3, 1}}, 1);
  a.parameters().setConstant(1.0);
  b.parameters().setConstant(3.0);
  b.soft_update_from(a, 0.25);
  EXPECT_TRUE((b.parameters().array() == 0.25 * 1.0 + 0.75 * 3.0).all());
  b.soft_update_from(a, 1.0);
  EXPECT_EQ(b.parameters(), a.parameters());
}

TEST(MLP, SaveLoadRoundTripsBitForBit) {
  Pcg64 rng(5);
  MLP<float> net({{3, 7, 2}, Activation::kTanh, Activation::kIdentity}, 4);
  initialize(net, rng);
  const std::string saved = net.save();
  MLP<float> other({{3, 7, 2}, Activation::kTanh, Activation::kIdentity}, 1);
  other.load(saved);
  EXPECT_EQ(std::memcmp(other.parameters().data(), net.parameters().data(), sizeof(float) * net.parameter_count()), 0);
  EXPECT_EQ(other.save(), saved);
}

TEST(MLP, LoadRejectsMismatch) {
  MLP<float> net({{3, 7, 2}}, 1);
  MLP<float> wrong({{3, 8, 2}}, 1);
  EXPECT_THROW(wrong.load(net.save()), Error);
  MLP<double> wrong_scalar({{3, 7, 2}}, 1);
  EXPECT_THROW(wrong_scalar.load(net.save()), Error);
  std::string corrupt = net.save();
  corrupt[corrupt.size() / 2] ^= 1;
  EXPECT_THROW(net.load(corrupt), Error);
}

TEST(MLP, BadInputNamesTheProblem) {
  MLP<float> net({{3, 4, 1}}, 2);
  Eigen::MatrixXf x(2, 1);
  try {
    net.forward(x);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("input has 2 rows"), std::string::npos);
  }
  EXPECT_THROW(net.forward(Eigen::MatrixXf(3, 3)), Error);
  EXPECT_THROW(MLP<float>({{3}}, 1), Error);
  EXPECT_THROW(parse_activation("sigmoid"), Error);
}

TEST(MLP, FloatMatchesDouble) {
  Pcg64 rng(9);
  MLP<double> d({{3, 64, 48, 1}, Activation::kReLU, Activation::kTanh}, 20);
  initialize(d, rng, InitConfig{-1});
  MLP<float> f({{3, 64, 48, 1}, Activation::kReLU, Activation::kTanh}, 20);
  f.parameters() = d.parameters().cast<float>();
  const Md x = random_matrix(rng, 3, 20);
  const Md yd = d.forward(x);
  const Eigen::MatrixXf yf = f.forward(x.cast<float>());
  EXPECT_LT((yd - yf.cast<double>()).cwiseAbs().maxCoeff(), 1e-5);
}

}  // namespace
}  // namespace pggpm::nn
