// SPDX-License-Identifier: MIT
// The log marginal likelihood against an independent long-double computation (Gaussian
// elimination with partial pivoting, no Cholesky) and its gradient against central
// differences, for isotropic and ARD kernels, one and several outputs; bad input.
#include "pggpm/gp/marginal_likelihood.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "gradient_check.hpp"
#include "pggpm/core/rng.hpp"

namespace {

using pggpm::test::expect_error;

using pggpm::gp::GPHyperparameters;
using pggpm::gp::MarginalLikelihood;
using pggpm::test::central_differences;
using pggpm::test::relative_error;

struct Data {
  Eigen::MatrixXd X, Y;  // d × n, D × n
};

Data random_data(Eigen::Index d, Eigen::Index D, Eigen::Index n, std::uint64_t seed) {
  pggpm::Pcg64 rng(seed);
  Data data{Eigen::MatrixXd(d, n), Eigen::MatrixXd(D, n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = 0; k < d; ++k) data.X(k, i) = rng.uniform(-2, 2);
    for (Eigen::Index o = 0; o < D; ++o)
      data.Y(o, i) = std::sin(data.X(0, i) * (o + 1)) + 0.3 * data.X(d - 1, i) + 0.05 * rng.normal();
  }
  return data;
}

// Σ_o [−½ yᵀK⁻¹y − ½ log|K| − n/2 log 2π] in long double: K built entry by entry from the
// kernel's formula, log|K| and K⁻¹Y by Gaussian elimination with partial pivoting.
long double reference(const Data& data, const GPHyperparameters& h) {
  const Eigen::Index n = data.X.cols(), d = data.X.rows(), D = data.Y.rows();
  const Eigen::Index L = h.kernel.length_scales.size();
  std::vector<std::vector<long double>> a(static_cast<std::size_t>(n),
                                          std::vector<long double>(static_cast<std::size_t>(n + D)));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      long double q = 0;
      for (Eigen::Index k = 0; k < d; ++k) {
        const long double l = h.kernel.length_scales[L == 1 ? 0 : k];
        const long double diff = static_cast<long double>(data.X(k, i)) - data.X(k, j);
        q += diff * diff / (l * l);
      }
      a[i][j] = static_cast<long double>(h.kernel.signal_variance) * std::exp(-q / 2) +
                (i == j ? static_cast<long double>(h.noise_variance) : 0.0L);
    }
    for (Eigen::Index o = 0; o < D; ++o) a[i][n + o] = data.Y(o, i);
  }
  long double log_det = 0;
  for (Eigen::Index c = 0; c < n; ++c) {
    Eigen::Index p = c;
    for (Eigen::Index r = c + 1; r < n; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[p][c])) p = r;
    std::swap(a[c], a[p]);  // a row swap flips the determinant's sign; |K| > 0 here
    log_det += std::log(std::fabs(a[c][c]));
    for (Eigen::Index r = c + 1; r < n; ++r) {
      const long double f = a[r][c] / a[c][c];
      for (Eigen::Index k = c; k < n + D; ++k) a[r][k] -= f * a[c][k];
    }
  }
  long double quad = 0;
  for (Eigen::Index o = 0; o < D; ++o) {
    std::vector<long double> x(static_cast<std::size_t>(n));
    for (Eigen::Index r = n - 1; r >= 0; --r) {
      long double s = a[r][n + o];
      for (Eigen::Index k = r + 1; k < n; ++k) s -= a[r][k] * x[k];
      x[r] = s / a[r][r];
    }
    for (Eigen::Index i = 0; i < n; ++i) quad += static_cast<long double>(data.Y(o, i)) * x[i];
  }
  const long double pi = 3.141592653589793238462643383279502884L;
  return -0.5L * quad - 0.5L * D * log_det - 0.5L * n * D * std::log(2 * pi);
}

GPHyperparameters params(double alpha, std::initializer_list<double> ls, double noise) {
  GPHyperparameters h;
  h.kernel.signal_variance = alpha;
  h.kernel.length_scales = Eigen::VectorXd(static_cast<Eigen::Index>(ls.size()));
  Eigen::Index i = 0;
  for (double l : ls) h.kernel.length_scales[i++] = l;
  h.noise_variance = noise;
  return h;
}

struct Case {
  const char* name;
  Eigen::Index d, D;
  GPHyperparameters h;
};

std::vector<Case> cases() {
  return {{"isotropic, 1 output", 3, 1, params(1.3, {0.9}, 0.02)},
          {"isotropic, 3 outputs", 3, 3, params(0.7, {1.4}, 0.005)},
          {"ARD, 1 output", 3, 1, params(2.0, {0.6, 1.5, 3.0}, 0.01)},
          {"ARD, 3 outputs", 4, 3, params(1.1, {0.8, 1.2, 2.5, 0.5}, 0.03)}};
}

TEST(MarginalLikelihood, MatchesAnIndependentLongDoubleComputation) {
  for (const Case& c : cases()) {
    const Data data = random_data(c.d, c.D, 60, 7);
    MarginalLikelihood ml(data.X, data.Y);
    double value = 0;
    ASSERT_TRUE(ml.evaluate(c.h, value)) << c.name;
    const double expected = static_cast<double>(reference(data, c.h));
    EXPECT_NEAR(value, expected, 1e-9 * std::fabs(expected)) << c.name;
  }
}

TEST(MarginalLikelihood, GradientMatchesCentralDifferences) {
  for (const Case& c : cases()) {
    const Data data = random_data(c.d, c.D, 50, 11);
    MarginalLikelihood ml(data.X, data.Y);
    Eigen::VectorXd theta = c.h.to_log(), analytic;
    double value = 0;
    ASSERT_TRUE(ml.evaluate(c.h, value, &analytic)) << c.name;
    ASSERT_EQ(analytic.size(), theta.size()) << c.name;
    const Eigen::VectorXd numeric = central_differences(theta, [&] {
      double v = 0;
      EXPECT_TRUE(ml.evaluate(GPHyperparameters::from_log(theta), v));
      return v;
    });
    EXPECT_LT(relative_error(analytic, numeric), 1e-6)
        << c.name << "\nanalytic " << analytic.transpose() << "\nnumeric  " << numeric.transpose();
  }
}

TEST(MarginalLikelihood, LogParametersRoundTrip) {
  const GPHyperparameters h = params(2.5, {0.3, 4.0}, 1e-3);
  const GPHyperparameters back = GPHyperparameters::from_log(h.to_log());
  EXPECT_NEAR(back.kernel.signal_variance, 2.5, 1e-14);
  EXPECT_NEAR(back.kernel.length_scales[0], 0.3, 1e-15);
  EXPECT_NEAR(back.kernel.length_scales[1], 4.0, 1e-14);
  EXPECT_NEAR(back.noise_variance, 1e-3, 1e-18);
}

TEST(MarginalLikelihood, NotPositiveDefiniteIsReportedNotThrown) {
  // Two identical points and a noise far below the rounding of α: K is singular in double.
  Eigen::MatrixXd X(1, 3);
  X << 0.5, 0.5, 0.5;
  const Eigen::MatrixXd Y = Eigen::MatrixXd::Ones(1, 3);
  MarginalLikelihood ml(X, Y);
  double value = 42;
  Eigen::VectorXd g;
  EXPECT_FALSE(ml.evaluate(params(1e6, {1.0}, 1e-12), value, &g));
  EXPECT_EQ(value, 42);
  EXPECT_EQ(g.size(), 0);
}

TEST(MarginalLikelihood, BadInputIsAClearError) {
  const Data data = random_data(2, 1, 10, 3);
  expect_error([&] { MarginalLikelihood(Eigen::MatrixXd(2, 0), Eigen::MatrixXd(1, 0)); }, {"n = 0"});
  expect_error([&] { MarginalLikelihood(data.X, data.Y.leftCols(9)); }, {"10 input points but 9 targets"});
  Eigen::MatrixXd bad = data.X;
  bad(1, 4) = std::nan("");
  expect_error([&] { MarginalLikelihood(bad, data.Y); }, {"input is NaN"});
  Eigen::MatrixXd bad_y = data.Y;
  bad_y(0, 2) = INFINITY;
  expect_error([&] { MarginalLikelihood(data.X, bad_y); }, {"target is NaN"});
  MarginalLikelihood ml(data.X, data.Y);
  double v = 0;
  expect_error([&] { ml.evaluate(params(1.0, {1.0, 1.0, 1.0}, 0.1), v); }, {"3 length-scales given"});
  expect_error([&] { ml.evaluate(params(1.0, {1.0}, -0.1), v); }, {"noise_variance"});
  expect_error([&] { ml.evaluate(params(-1.0, {1.0}, 0.1), v); }, {"signal_variance"});
}

}  // namespace
