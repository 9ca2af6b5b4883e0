// SPDX-License-Identifier: MIT
// Type-II maximum likelihood: on data drawn from a GP with known hyper-parameters the fit
// recovers them (lenient, stated tolerances) and raises the likelihood; it is
// deterministic; bad input is a clear error.
#include "pggpm/gp/hyperparameter_fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <string>

#include "expect_error.hpp"
#include "pggpm/core/rng.hpp"

namespace {

using pggpm::test::expect_error;

using pggpm::gp::fit_hyperparameters;
using pggpm::gp::GPHyperparameters;
using pggpm::gp::HyperparameterFitConfig;
using pggpm::gp::MarginalLikelihood;

struct Data {
  Eigen::MatrixXd X, Y;
};

// n inputs uniform in [−3, 3]^d; D independent draws f ~ N(0, K_f) at them plus noise.
Data sample_gp(const GPHyperparameters& truth, Eigen::Index d, Eigen::Index D, Eigen::Index n, std::uint64_t seed) {
  pggpm::Pcg64 rng(seed);
  Data data{Eigen::MatrixXd(d, n), Eigen::MatrixXd(D, n)};
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index k = 0; k < d; ++k) data.X(k, i) = rng.uniform(-3, 3);
  const pggpm::gp::SquaredExponentialKernel<Eigen::Dynamic> kernel(truth.kernel, d);
  Eigen::MatrixXd K = kernel.gram(data.X.transpose());
  K.diagonal().array() += 1e-8 * truth.kernel.signal_variance;
  const Eigen::MatrixXd L = K.llt().matrixL();
  for (Eigen::Index o = 0; o < D; ++o) {
    Eigen::VectorXd z(n), e(n);
    for (Eigen::Index i = 0; i < n; ++i) z[i] = rng.normal();
    for (Eigen::Index i = 0; i < n; ++i) e[i] = rng.normal();
    data.Y.row(o) = (L * z + std::sqrt(truth.noise_variance) * e).transpose();
  }
  return data;
}

GPHyperparameters make(double alpha, const Eigen::VectorXd& ls, double noise) {
  GPHyperparameters h;
  h.kernel.signal_variance = alpha;
  h.kernel.length_scales = ls;
  h.noise_variance = noise;
  return h;
}

// A factor of the truth either way: |log(found / truth)| <= log(factor).
void expect_within_factor(double found, double truth, double factor, const char* what) {
  EXPECT_LE(std::fabs(std::log(found / truth)), std::log(factor)) << what << ": found " << found << ", truth " << truth;
}

TEST(HyperparameterFit, RecoversArdHyperparametersOfASampledGP) {
  // Tolerances (n = 300, 2 outputs): length-scales within 1.3×, α within 2×, σn² within 1.5×.
  const GPHyperparameters truth = make(1.5, (Eigen::VectorXd(2) << 0.8, 2.0).finished(), 0.01);
  const Data data = sample_gp(truth, 2, 2, 300, 2024);
  const GPHyperparameters start = make(1.0, Eigen::VectorXd::Ones(2), 0.1);
  const auto r = fit_hyperparameters(data.X, data.Y, start);
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.converged) << r.projected_gradient;
  EXPECT_GT(r.log_likelihood, r.initial_log_likelihood + 100);
  expect_within_factor(r.hyperparameters.kernel.length_scales[0], 0.8, 1.3, "l_1");
  expect_within_factor(r.hyperparameters.kernel.length_scales[1], 2.0, 1.3, "l_2");
  expect_within_factor(r.hyperparameters.kernel.signal_variance, 1.5, 2.0, "alpha");
  expect_within_factor(r.hyperparameters.noise_variance, 0.01, 1.5, "noise");
  // The reported likelihood is the likelihood at the reported point, and at least the truth's.
  MarginalLikelihood ml(data.X, data.Y);
  double at_fit = 0, at_truth = 0;
  ASSERT_TRUE(ml.evaluate(r.hyperparameters, at_fit));
  ASSERT_TRUE(ml.evaluate(truth, at_truth));
  EXPECT_EQ(at_fit, r.log_likelihood);
  EXPECT_GE(at_fit, at_truth - 1e-6 * std::fabs(at_truth));
}

TEST(HyperparameterFit, RecoversAnIsotropicLengthScaleWithOneOutput) {
  // Tolerances (n = 300, 1 output): l within 1.3×, α within 3×, σn² within 1.5×.
  const GPHyperparameters truth = make(0.5, Eigen::VectorXd::Constant(1, 1.2), 0.004);
  const Data data = sample_gp(truth, 3, 1, 300, 77);
  const auto r = fit_hyperparameters(data.X, data.Y, make(1.0, Eigen::VectorXd::Constant(1, 3.0), 0.05));
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.hyperparameters.kernel.length_scales.size(), 1);
  EXPECT_TRUE(r.converged) << r.projected_gradient;
  EXPECT_GT(r.log_likelihood, r.initial_log_likelihood);
  expect_within_factor(r.hyperparameters.kernel.length_scales[0], 1.2, 1.3, "l");
  expect_within_factor(r.hyperparameters.kernel.signal_variance, 0.5, 3.0, "alpha");
  expect_within_factor(r.hyperparameters.noise_variance, 0.004, 1.5, "noise");
}

TEST(HyperparameterFit, IsDeterministicAndKeepsWithinBounds) {
  const GPHyperparameters truth = make(1.0, (Eigen::VectorXd(2) << 0.5, 1.0).finished(), 1e-3);
  const Data data = sample_gp(truth, 2, 1, 120, 5);
  HyperparameterFitConfig c;
  c.restarts = 2;
  c.seed = 9;
  c.max_length_scale = 0.7;  // binds l_2 (truth 1.0)
  const auto a = fit_hyperparameters(data.X, data.Y, make(1.0, Eigen::VectorXd::Constant(2, 0.6), 0.01), c);
  const auto b = fit_hyperparameters(data.X, data.Y, make(1.0, Eigen::VectorXd::Constant(2, 0.6), 0.01), c);
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.hyperparameters.to_log(), b.hyperparameters.to_log());
  EXPECT_EQ(a.log_likelihood, b.log_likelihood);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_LE(a.hyperparameters.kernel.length_scales.maxCoeff(), 0.7 * (1 + 1e-12));
  EXPECT_NEAR(a.hyperparameters.kernel.length_scales[1], 0.7, 1e-9);
  const double v = data.Y.squaredNorm() / 120;  // the variance bounds are relative to it
  EXPECT_GE(a.hyperparameters.noise_variance, c.min_noise_variance * v * (1 - 1e-12));
  EXPECT_LE(a.hyperparameters.kernel.signal_variance, c.max_signal_variance * v * (1 + 1e-12));
}

TEST(HyperparameterFit, BadInputIsAClearError) {
  const GPHyperparameters start = make(1.0, Eigen::VectorXd::Ones(1), 0.1);
  Eigen::MatrixXd X = Eigen::MatrixXd::Random(2, 20), Y = Eigen::MatrixXd::Random(1, 20);
  expect_error([&] { fit_hyperparameters(Eigen::MatrixXd(2, 0), Eigen::MatrixXd(1, 0), start); }, {"n = 0"});
  expect_error([&] { fit_hyperparameters(X, Y.leftCols(19), start); }, {"20 input points but 19 targets"});
  Eigen::MatrixXd bad = Y;
  bad(0, 3) = std::nan("");
  expect_error([&] { fit_hyperparameters(X, bad, start); }, {"target is NaN"});
  expect_error([&] { fit_hyperparameters(X, Y, make(1.0, Eigen::VectorXd::Ones(3), 0.1)); }, {"3 start length-scales"});
  expect_error([&] { fit_hyperparameters(X, Y, make(1.0, Eigen::VectorXd::Ones(1), 0.0)); }, {"non-positive"});
  HyperparameterFitConfig c;
  c.min_noise_variance = 0;
  expect_error([&] { fit_hyperparameters(X, Y, start, c); }, {"noise_variance bounds"});
  c = {};
  c.max_iterations = 0;
  expect_error([&] { fit_hyperparameters(X, Y, start, c); }, {"max_iterations"});
}

}  // namespace
