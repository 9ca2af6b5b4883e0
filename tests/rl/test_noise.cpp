// SPDX-License-Identifier: MIT
#include "pggpm/rl/noise.hpp"

#include <gtest/gtest.h>

namespace pggpm::rl {
namespace {

TEST(GaussianNoise, MomentsPerDimension) {
  GaussianNoise noise(Eigen::Vector2d(0.2, 1.5));
  Pcg64 rng(1);
  const int n = 200000;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sq = Eigen::Vector2d::Zero(), x;
  for (int i = 0; i < n; ++i) {
    noise.sample(rng, x);
    sum += x;
    sq += x.cwiseProduct(x);
  }
  const Eigen::Vector2d mean = sum / n, var = sq / n - mean.cwiseProduct(mean);
  EXPECT_NEAR(mean[0], 0, 5 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(mean[1], 0, 5 * 1.5 / std::sqrt(n));
  EXPECT_NEAR(var[0], 0.04, 0.04 * 0.02);
  EXPECT_NEAR(var[1], 2.25, 2.25 * 0.02);
}

TEST(OrnsteinUhlenbeckNoise, StationaryVarianceAndAutocorrelation) {
  // x_{t+1} = ρ x_t + σ√dt ε with ρ = 1 − θ dt: stationary variance σ² dt / (1 − ρ²),
  // lag-1 autocorrelation ρ.
  const double sigma = 0.3, theta = 0.5, dt = 0.1, rho = 1 - theta * dt;
  OrnsteinUhlenbeckNoise noise(Eigen::VectorXd::Constant(1, sigma), theta, dt);
  Pcg64 rng(2);
  Eigen::VectorXd x(1);
  for (int i = 0; i < 1000; ++i) noise.sample(rng, x);  // burn in
  const int n = 400000;
  double sum = 0, sq = 0, lag = 0, prev = x[0];
  for (int i = 0; i < n; ++i) {
    noise.sample(rng, x);
    sum += x[0];
    sq += x[0] * x[0];
    lag += x[0] * prev;
    prev = x[0];
  }
  const double var = sq / n - (sum / n) * (sum / n);
  const double expected_var = sigma * sigma * dt / (1 - rho * rho);
  EXPECT_NEAR(var, expected_var, 0.05 * expected_var);
  EXPECT_NEAR((lag / n) / var, rho, 0.01);
  EXPECT_NEAR(sum / n, 0.0, 0.05 * std::sqrt(expected_var));
}

TEST(OrnsteinUhlenbeckNoise, ResetAndFirstStep) {
  OrnsteinUhlenbeckNoise noise(Eigen::VectorXd::Constant(1, 0.2));
  Pcg64 rng(3), copy(3);
  Eigen::VectorXd x(1);
  noise.sample(rng, x);
  // From x0 = 0 the first draw is σ√dt ε.
  EXPECT_DOUBLE_EQ(x[0], 0.2 * std::sqrt(1e-2) * copy.normal());
  noise.reset();
  EXPECT_EQ(noise.state()[0], 0.0);
}

TEST(Noise, SaveLoadContinuesIdentically) {
  OrnsteinUhlenbeckNoise a(Eigen::Vector2d(0.2, 0.4));
  Pcg64 rng(4);
  Eigen::VectorXd x(2), y(2);
  for (int i = 0; i < 10; ++i) a.sample(rng, x);
  OrnsteinUhlenbeckNoise b(Eigen::Vector2d(1, 1), 0.9, 0.5);
  b.load(a.save());
  EXPECT_EQ(b.save(), a.save());
  Pcg64 r1 = rng, r2 = rng;
  a.sample(r1, x);
  b.sample(r2, y);
  EXPECT_EQ(x, y);
  GaussianNoise g(Eigen::VectorXd::Constant(1, 0.1)), h(Eigen::VectorXd::Constant(1, 0.7));
  h.load(g.save());
  EXPECT_EQ(h.sigma(), g.sigma());
  EXPECT_THROW(g.load(a.save()), Error);  // wrong record type
}

TEST(Noise, RejectsBadInput) {
  EXPECT_THROW(GaussianNoise(Eigen::VectorXd::Constant(1, -1)), Error);
  EXPECT_THROW(OrnsteinUhlenbeckNoise(Eigen::VectorXd::Constant(1, 0.2), 0.15, 0.0), Error);
  GaussianNoise g(Eigen::VectorXd::Constant(1, 0.1));
  Pcg64 rng(1);
  Eigen::VectorXd x(2);
  EXPECT_THROW(g.sample(rng, x), Error);
}

}  // namespace
}  // namespace pggpm::rl
