// SPDX-License-Identifier: MIT
#include "pggpm/gp/kernel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "gradient_check.hpp"
#include "pggpm/core/rng.hpp"

namespace {

using pggpm::gp::SquaredExponentialConfig;
using pggpm::gp::SquaredExponentialKernel;
using pggpm::test::central_differences;

template <class Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 4> random_points(Eigen::Index n, std::uint64_t seed) {
  pggpm::Pcg64 rng(seed);
  Eigen::Matrix<Scalar, Eigen::Dynamic, 4> P(n, 4);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int d = 0; d < 4; ++d) P(i, d) = static_cast<Scalar>(rng.uniform(-3, 3));
  return P;
}

SquaredExponentialConfig ard_config() {
  SquaredExponentialConfig c;
  c.signal_variance = 2.5;
  c.length_scales = (Eigen::VectorXd(4) << 0.7, 1.3, 2.0, 0.9).finished();
  return c;
}

template <class Scalar>
class KernelProperties : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(KernelProperties, Scalars);

TYPED_TEST(KernelProperties, GramIsSymmetricAndPositiveSemidefinite) {
  using S = TypeParam;
  for (const auto& cfg : {SquaredExponentialConfig{}, ard_config()}) {
    SquaredExponentialKernel<4, S> k(cfg);
    const auto P = random_points<S>(60, 1);
    const auto K = k.gram(P);
    // Symmetric to rounding: the vectorised and the scalar exp may differ in the last bit.
    const S eps = std::numeric_limits<S>::epsilon();
    EXPECT_LE((K - K.transpose()).cwiseAbs().maxCoeff(), 4 * eps * k.diagonal());
    EXPECT_EQ(K.diagonal(), decltype(K)::Constant(60, 1, k.diagonal()));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K.template cast<double>());
    const double tol = (std::is_same_v<S, float> ? 1e-5 : 1e-12) * 60 * cfg.signal_variance;
    EXPECT_GT(es.eigenvalues().minCoeff(), -tol);
  }
}

TYPED_TEST(KernelProperties, ColumnEqualsPointwiseValues) {
  using S = TypeParam;
  SquaredExponentialKernel<4, S> k(ard_config());
  const auto P = random_points<S>(33, 2);
  const Eigen::Matrix<S, 4, 1> x = random_points<S>(1, 3).row(0).transpose();
  Eigen::Matrix<S, Eigen::Dynamic, 1> col(33);
  k.column(P, x, col);
  for (Eigen::Index i = 0; i < 33; ++i) {
    const Eigen::Matrix<S, 4, 1> p = P.row(i).transpose();
    // Direct formula, written out here.
    double r2 = 0;
    for (int d = 0; d < 4; ++d) r2 += std::pow((double(p[d]) - double(x[d])) / ard_config().length_scales[d], 2);
    const double tol = std::is_same_v<S, float> ? 1e-5 : 1e-14;
    EXPECT_NEAR(col[i], 2.5 * std::exp(-r2 / 2), tol);
    EXPECT_EQ(k(p, x), k(x, p));
  }
}

TEST(Kernel, IsotropicEqualsARDWithEqualLengthScales) {
  SquaredExponentialConfig iso;
  iso.length_scales = Eigen::VectorXd::Constant(1, 1.7);
  SquaredExponentialConfig ard = iso;
  ard.length_scales = Eigen::VectorXd::Constant(4, 1.7);
  const auto P = random_points<double>(20, 4);
  EXPECT_EQ(SquaredExponentialKernel<4>(iso).gram(P), SquaredExponentialKernel<4>(ard).gram(P));
  EXPECT_EQ(SquaredExponentialKernel<Eigen::Dynamic>(iso, 4).gram(P), SquaredExponentialKernel<4>(iso).gram(P));
}

TEST(Kernel, InputGradientMatchesCentralDifferences) {
  SquaredExponentialKernel<4> k(ard_config());
  const auto P = random_points<double>(40, 5);
  for (Eigen::Index i = 0; i + 1 < 40; i += 2) {
    Eigen::Vector4d a = P.row(i).transpose(), g;
    const Eigen::Vector4d b = P.row(i + 1).transpose() * 0.3;
    k.gradient_input(a, b, g);
    const Eigen::VectorXd fd = central_differences(a, [&] { return k(a, b); });
    EXPECT_LT((g - fd).norm(), 1e-7 * (g + fd).norm() + 1e-12) << g.transpose() << " vs " << fd.transpose();
  }
}

TEST(Kernel, LogHyperParameterGradientMatchesCentralDifferences) {
  const auto P = random_points<double>(20, 6);
  for (const auto& base : {SquaredExponentialConfig{}, ard_config()}) {
    SquaredExponentialKernel<4> k(base);
    const Eigen::Index n = 1 + base.length_scales.size();
    // θ = (log σ_f², log l_1, …): the kernel as a function of its log hyper-parameters.
    Eigen::VectorXd theta(n);
    theta[0] = std::log(base.signal_variance);
    theta.tail(n - 1) = base.length_scales.array().log().matrix();
    const auto kernel_at = [&] {
      SquaredExponentialConfig c = base;
      c.signal_variance = std::exp(theta[0]);
      c.length_scales = theta.tail(n - 1).array().exp().matrix();
      return SquaredExponentialKernel<4>(c);
    };
    for (Eigen::Index i = 0; i + 1 < 20; i += 2) {
      const Eigen::Vector4d a = P.row(i).transpose(), b = P.row(i + 1).transpose() * 0.5;
      Eigen::VectorXd g(n);
      k.gradient_log_hyper(a, b, g);
      const Eigen::VectorXd fd = central_differences(theta, [&] { return kernel_at()(a, b); });
      EXPECT_LT((g - fd).norm(), 1e-7 * (g + fd).norm() + 1e-14) << g.transpose() << " vs " << fd.transpose();
    }
  }
}

TEST(Kernel, RejectsInvalidConfiguration) {
  auto expect_bad = [](const SquaredExponentialConfig& c, const char* needle) {
    try {
      SquaredExponentialKernel<4> k(c);
      ADD_FAILURE() << "accepted";
    } catch (const pggpm::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  SquaredExponentialConfig c;
  c.signal_variance = 0;
  expect_bad(c, "signal_variance");
  c = {};
  c.length_scales = Eigen::VectorXd::Constant(2, 1.0);
  expect_bad(c, "length-scales");
  c.length_scales = Eigen::VectorXd::Constant(1, -1.0);
  expect_bad(c, "length_scales[0]");
  c.length_scales = Eigen::VectorXd::Constant(1, std::numeric_limits<double>::quiet_NaN());
  expect_bad(c, "length_scales[0]");
}

}  // namespace
