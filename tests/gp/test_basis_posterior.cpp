// SPDX-License-Identifier: MIT
// gp/detail/basis_posterior.hpp: repair_covariance(), which replaces an indefinite Σ by
// L D₊ Lᵀ (docs/spec.md §4.4): against a hand computation, Eigen's eigenvalues (the
// result is positive semi-definite) and a positive definite Σ, which it must keep.
#include "pggpm/gp/detail/basis_posterior.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "pggpm/core/rng.hpp"

namespace {

using Posterior = pggpm::gp::detail::BasisPosterior<double, 2, 1, Eigen::Dynamic>;

// A posterior of m basis points whose Σ is `sigma` (its lower triangle is what is kept).
Posterior with_covariance(const Eigen::MatrixXd& sigma) {
  Posterior p;
  const Eigen::Index m = sigma.rows();
  p.allocate_posterior(m + 1, 2, 1, pggpm::gp::UpdateMode::kCholesky, false, 0.0);
  p.size_ = m;
  p.cov(m).triangularView<Eigen::Lower>() = sigma;
  return p;
}

Eigen::MatrixXd covariance_of(const Posterior& p) {
  const Eigen::Index m = p.size_;
  return p.cov(m).selfadjointView<Eigen::Lower>();
}

Eigen::MatrixXd random_spd(Eigen::Index n, std::uint64_t seed) {
  pggpm::Pcg64 rng(seed);
  Eigen::MatrixXd B(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) B(i, j) = rng.normal();
  return B * B.transpose() / double(n) + 0.01 * Eigen::MatrixXd::Identity(n, n);
}

TEST(BasisPosteriorRepair, MatchesTheHandComputedClampedFactorisation) {
  // [[1, 2], [2, 1]] (eigenvalues 3 and −1): d₀ = 1, L₁₀ = 2, d₁ = 1 − 4 = −3 → 0, so
  // L D₊ Lᵀ = [[1, 2], [2, 4]].
  Eigen::MatrixXd sigma(2, 2);
  sigma << 1, 2, 2, 1;
  Posterior p = with_covariance(sigma);
  p.repair_covariance(2);
  Eigen::MatrixXd expected(2, 2);
  expected << 1, 2, 2, 4;
  EXPECT_TRUE(covariance_of(p).isApprox(expected, 1e-15)) << covariance_of(p);
}

TEST(BasisPosteriorRepair, KeepsAPositiveDefiniteCovariance) {
  const Eigen::MatrixXd sigma = random_spd(12, 3);
  Posterior p = with_covariance(sigma);
  p.repair_covariance(12);
  EXPECT_LE((covariance_of(p) - sigma).cwiseAbs().maxCoeff(), 1e-13 * sigma.cwiseAbs().maxCoeff());
}

TEST(BasisPosteriorRepair, LeavesAnIndefiniteCovariancePositiveSemiDefinite) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    Eigen::MatrixXd sigma = random_spd(12, 10 + seed);
    pggpm::Pcg64 rng(100 + seed);
    Eigen::VectorXd v(12);
    for (Eigen::Index i = 0; i < 12; ++i) v[i] = rng.normal();
    sigma -= 2.0 * v * v.transpose() / v.squaredNorm() * sigma.diagonal().maxCoeff();
    ASSERT_LT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sigma).eigenvalues().minCoeff(), -0.1);
    Posterior p = with_covariance(sigma);
    p.repair_covariance(12);
    const Eigen::MatrixXd repaired = covariance_of(p);
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(repaired).eigenvalues().minCoeff();
    EXPECT_GE(smallest, -1e-12 * repaired.cwiseAbs().maxCoeff()) << "seed " << seed;
    // A positive leading pivot is kept as it is.
    ASSERT_GT(sigma(0, 0), 0.0);
    EXPECT_NEAR(repaired(0, 0), sigma(0, 0), 1e-14 * std::abs(sigma(0, 0)));
  }
}

}  // namespace
