// SPDX-License-Identifier: MIT
#include "pggpm/gp/sparse_online_gp.hpp"
#include "pggpm/gp/sparse_online_gp_io.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <string>

#include "expect_error.hpp"
#include "gp_reference.hpp"
#include "pggpm/io/binary.hpp"
#include "sanitizers.hpp"

namespace {

using pggpm::gp::AddOutcome;
using pggpm::gp::BudgetPolicy;
using pggpm::gp::NonNovelPolicy;
using pggpm::gp::SparseOnlineGPConfig;
using pggpm::gp::UpdateMode;
using namespace pggpm::test;

constexpr auto Dyn = Eigen::Dynamic;

// Smooth synthetic data in d inputs, D outputs, moderately conditioned.
struct Data {
  Eigen::MatrixXd X, Y;
};
Data smooth_data(Eigen::Index n, Eigen::Index d, Eigen::Index D, std::uint64_t seed) {
  pggpm::Pcg64 rng(seed);
  Data out{Eigen::MatrixXd(n, d), Eigen::MatrixXd(n, D)};
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < d; ++j) out.X(i, j) = rng.uniform(-2, 2);
    for (Eigen::Index o = 0; o < D; ++o)
      out.Y(i, o) = std::sin(out.X(i, 0) + 0.5 * o) + 0.3 * out.X.row(i).sum() * (o + 1) + 0.01 * rng.normal();
  }
  return out;
}

SparseOnlineGPConfig exact_config(UpdateMode mode, double ls = 1.0, double noise = 1e-2) {
  SparseOnlineGPConfig c;
  c.kernel.signal_variance = 1.5;
  c.kernel.length_scales = Eigen::VectorXd::Constant(1, ls);
  c.noise_variance = noise;
  c.novelty_threshold = 0.0;
  c.budget = 200;
  c.mode = mode;
  return c;
}

template <class GP>
GP make(const SparseOnlineGPConfig& c, Eigen::Index d, Eigen::Index D) {
  return GP(c, d - 1, 1, D);
}

template <class GP>
void feed(GP& gp, const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, Eigen::Index from = 0, Eigen::Index to = -1) {
  using S = typename GP::Scalar;
  if (to < 0) to = X.rows();
  typename GP::Input x(X.cols());
  typename GP::Output y(Y.cols());
  for (Eigen::Index i = from; i < to; ++i) {
    x = X.row(i).transpose().cast<S>();
    y = Y.row(i).transpose().cast<S>();
    ASSERT_FALSE(gp.add(x, y).refactorization_failed()) << "sample " << i;
  }
}

// Compares the model's basis posterior and predictions at test points with a reference.
template <class GP, class Ref>
void expect_matches(const GP& gp, const Ref& ref, const MatL& mu_ref, const MatL& sigma_ref, const Eigen::MatrixXd& T,
                    double tol, double posterior_tol = -1) {
  using S = typename GP::Scalar;
  if (posterior_tol < 0) posterior_tol = tol;
  EXPECT_LE(rel_diff(gp.posterior_mean(), mu_ref), posterior_tol);
  EXPECT_LE(rel_diff(gp.posterior_covariance(), sigma_ref), posterior_tol);
  typename GP::Output mean(gp.output_dim());
  LD worst_mean = 0, worst_var = 0, var_scale = 0, mean_scale = 0;
  for (Eigen::Index i = 0; i < T.rows(); ++i) {
    const typename GP::Input x = T.row(i).transpose().cast<S>();
    const LD v = gp.predict(x, mean);
    const VecL m_ref = ref.mean(T.row(i));
    worst_mean = std::max(worst_mean, max_abs_diff(mean, m_ref));
    mean_scale = std::max(mean_scale, m_ref.cwiseAbs().maxCoeff());
    const LD v_ref = ref.latent_variance(T.row(i));
    worst_var = std::max(worst_var, std::abs(v - v_ref));
    var_scale = std::max(var_scale, std::abs(v_ref));
  }
  EXPECT_LE(worst_mean / mean_scale, tol) << "predictive mean";
  EXPECT_LE(worst_var / var_scale, tol) << "predictive variance";
}

// ---------------------------------------------------------------------------------------
// Below budget with ν = 0: the recursion is the exact batch GP (docs/spec.md §4.3).

template <class GP>
void check_exact(UpdateMode mode, Eigen::Index d, Eigen::Index D, double tol, Eigen::Index n = 60, double ls = 1.0) {
  const Data data = smooth_data(n, d, D, 11 + D);
  const Data test = smooth_data(25, d, D, 99);
  auto c = exact_config(mode, ls);
  GP gp = make<GP>(c, d, D);
  Eigen::VectorXd f0 = Eigen::VectorXd::LinSpaced(D, 0.25, -0.5);
  gp.set_prior_mean(f0.cast<typename GP::Scalar>());
  feed(gp, data.X, data.Y);
  ASSERT_EQ(gp.size(), n);
  ReferenceKernel kernel(c.kernel.signal_variance, c.kernel.length_scales, d);
  ExactGP exact(kernel, data.X, data.Y, c.noise_variance, f0);
  expect_matches(gp, exact, exact.posterior_mean(), exact.posterior_covariance(), test.X, tol);
}

TEST(SparseOnlineGPExact, RobustDoubleSingleOutput) {
  check_exact<pggpm::gp::SparseOnlineGP<3, 1, 1>>(UpdateMode::kCholesky, 4, 1, 1e-8);
}
TEST(SparseOnlineGPExact, RobustDoubleThreeOutputs) {
  check_exact<pggpm::gp::SparseOnlineGP<3, 1>>(UpdateMode::kCholesky, 4, 3, 1e-8);
}
TEST(SparseOnlineGPExact, RobustDoubleDynamicDimensions) {
  check_exact<pggpm::gp::SparseOnlineGP<Dyn, Dyn, Dyn>>(UpdateMode::kCholesky, 5, 2, 1e-8);
}
TEST(SparseOnlineGPExact, PaperDoubleThreeOutputs) {
  check_exact<pggpm::gp::SparseOnlineGP<3, 1>>(UpdateMode::kRecursiveInverse, 4, 3, 1e-8);
}
TEST(SparseOnlineGPExact, PaperDoubleDynamicDimensions) {
  check_exact<pggpm::gp::SparseOnlineGP<Dyn, Dyn, Dyn>>(UpdateMode::kRecursiveInverse, 4, 2, 1e-8, 40);
}
// float: a small, well-conditioned problem; accuracy is float's (≈ ε·λmax(K)/σn²), not 1e-8.
TEST(SparseOnlineGPExact, RobustFloatSmall) {
  check_exact<pggpm::gp::SparseOnlineGP<1, 1, 2, float>>(UpdateMode::kCholesky, 2, 2, 1e-3, 15, 0.5);
}
TEST(SparseOnlineGPExact, PaperFloatSmall) {
  check_exact<pggpm::gp::SparseOnlineGP<1, 1, 2, float>>(UpdateMode::kRecursiveInverse, 2, 2, 1e-3, 15, 0.5);
}

TEST(SparseOnlineGPExact, BatchPredictionEqualsSinglePrediction) {
  const Data data = smooth_data(40, 4, 3, 3);
  pggpm::gp::SparseOnlineGP<3, 1> gp(exact_config(UpdateMode::kCholesky));
  feed(gp, data.X, data.Y);
  const Eigen::MatrixXd T = smooth_data(17, 4, 3, 4).X.transpose();
  Eigen::MatrixXd means(3, 17), means_only(3, 17);
  Eigen::VectorXd vars(17);
  gp.predict(T, means, vars);
  gp.predict_mean(T, means_only);
  for (Eigen::Index i = 0; i < 17; ++i) {
    Eigen::Vector3d m;
    const double v = gp.predict(T.col(i), m);
    EXPECT_EQ(m, means.col(i));
    EXPECT_EQ(m, means_only.col(i));
    EXPECT_EQ(v, vars[i]);
  }
}

TEST(SparseOnlineGPExact, EmptyModelPredictsThePrior) {
  pggpm::gp::SparseOnlineGP<3, 1> gp;
  gp.set_prior_mean(Eigen::Vector3d(1, 2, 3));
  Eigen::Vector3d m;
  EXPECT_EQ(gp.predict(Eigen::Vector4d::Zero(), m), 1.0);
  EXPECT_EQ(m, Eigen::Vector3d(1, 2, 3));
}

// ---------------------------------------------------------------------------------------
// Stress: pendulum inputs with l = 7 and a tiny ν drive cond(K) past 1e10. With
// Algorithm 1's discard policy the model is the exact GP on the points it kept.

template <class GP>
LD stress_error(GP& gp, const PendulumLikeData& data, const PendulumLikeData& test, double noise, LD* cond) {
  feed(gp, data.X, data.Y);
  const Eigen::MatrixXd B = gp.basis().template cast<double>();
  ReferenceKernel kernel(1.0, Eigen::VectorXd::Constant(1, 7.0), 4);
  // The model's basis points are a subset of the data; their targets in the same order.
  Eigen::MatrixXd YB(B.rows(), 3);
  for (Eigen::Index i = 0; i < B.rows(); ++i)
    for (Eigen::Index j = 0; j < data.X.rows(); ++j)
      if (data.X.row(j) == B.row(i)) YB.row(i) = data.Y.row(j);
  ExactGP exact(kernel, B, YB, noise, Eigen::VectorXd::Zero(3));
  *cond = condition_number(exact.K);
  LD worst = 0;
  Eigen::Vector3d m;
  for (Eigen::Index i = 0; i < test.X.rows(); ++i) {
    gp.predict(test.X.row(i).transpose(), m);
    worst = std::max(worst, max_abs_diff(m, exact.mean(test.X.row(i))));
  }
  return worst;
}

TEST(SparseOnlineGPStress, RobustStaysExactPastCondition1e10WhileThePaperRecursionDrifts) {
  const auto data = pendulum_like(2000, 5);
  const auto test = pendulum_like(200, 6);
  SparseOnlineGPConfig c;      // paper kernel α = 1, l = 7
  c.novelty_threshold = 1e-9;  // cond(K) ≈ 1e14 on the kept points
  c.non_novel = NonNovelPolicy::kDiscard;
  c.drift_check_interval = 0;  // the paper's recursion, untouched

  pggpm::gp::SparseOnlineGP<3, 1> robust(c);
  LD cond_robust = 0;
  const LD err_robust = stress_error(robust, data, test, c.noise_variance, &cond_robust);

  c.mode = UpdateMode::kRecursiveInverse;
  pggpm::gp::SparseOnlineGP<3, 1> paper(c);
  LD cond_paper = 0;
  const LD err_paper = stress_error(paper, data, test, c.noise_variance, &cond_paper);

  EXPECT_GT(cond_robust, 1e10) << "basis " << robust.size();
  EXPECT_LT(err_robust, 1e-6) << "basis " << robust.size() << ", cond " << static_cast<double>(cond_robust);
  // The paper's recursive K⁻¹ loses accuracy: its predictions leave the exact GP on its
  // own basis, and its inverse no longer inverts K.
  EXPECT_GT(err_paper, 1e3 * err_robust) << "paper basis " << paper.size();
  EXPECT_GT(paper.check_drift(), 1e-3);
  EXPECT_LT(robust.check_drift(), 1e-12);
  std::printf("stress: robust m=%lld cond=%.2Le err=%.2Le | paper m=%lld cond=%.2Le err=%.2Le drift=%.2e\n",
              static_cast<long long>(robust.size()), cond_robust, err_robust, static_cast<long long>(paper.size()),
              cond_paper, err_paper, paper.stats().last_drift);
}

TEST(SparseOnlineGPStress, DriftCheckRefactorisesThePaperInverse) {
  const auto data = pendulum_like(1000, 8);
  SparseOnlineGPConfig c;
  c.novelty_threshold = 1e-7;
  c.mode = UpdateMode::kRecursiveInverse;
  c.non_novel = NonNovelPolicy::kDiscard;
  c.drift_check_interval = 0;
  pggpm::gp::SparseOnlineGP<3, 1> gp(c);
  feed(gp, data.X, data.Y);
  const double before = gp.check_drift();
  ASSERT_TRUE(gp.refactorize());
  const double after = gp.check_drift();
  EXPECT_GT(before, 1e-6);
  EXPECT_LT(after, before * 1e-2);
  // The re-inverted Q equals a fresh inverse of K on the basis.
  ReferenceKernel kernel(1.0, Eigen::VectorXd::Constant(1, 7.0), 4);
  const MatL K = kernel.gram(gp.basis());
  const MatL QK = gp.inverse_gram().template cast<LD>() * K;
  EXPECT_LT((QK - MatL::Identity(K.rows(), K.rows())).cwiseAbs().maxCoeff(), 1e-2 * before);
}

// ---------------------------------------------------------------------------------------
// Projected updates: the closed form of Csató & Opper's update (DTC), and with the
// residual the FITC-like variant.

void check_projected(UpdateMode mode, bool residual) {
  const Data data = smooth_data(400, 3, 2, 21);
  const Data test = smooth_data(20, 3, 2, 22);
  auto c = exact_config(mode, 1.5, 5e-2);
  c.budget = 25;
  c.budget_full = BudgetPolicy::kStop;
  c.non_novel = NonNovelPolicy::kProject;
  c.projected_residual = residual;
  pggpm::gp::SparseOnlineGP<2, 1, 2> gp(c);
  feed(gp, data.X, data.Y);
  ASSERT_EQ(gp.size(), 25);
  EXPECT_EQ(gp.stats().projected, 375u);
  ReferenceKernel kernel(c.kernel.signal_variance, c.kernel.length_scales, 3);
  const auto ref =
      projected_posterior(kernel, data.X.cast<LD>(), data.Y.cast<LD>(), 25, c.noise_variance, VecL::Zero(2), residual);
  expect_matches(gp, ref, ref.mu, ref.sigma, test.X, 1e-8);
}

TEST(SparseOnlineGPProjected, RobustMatchesClosedForm) { check_projected(UpdateMode::kCholesky, false); }
TEST(SparseOnlineGPProjected, RobustWithResidualMatchesClosedForm) { check_projected(UpdateMode::kCholesky, true); }
TEST(SparseOnlineGPProjected, PaperMatchesClosedForm) { check_projected(UpdateMode::kRecursiveInverse, false); }

TEST(SparseOnlineGPProjected, StaysExactOverAHundredThousandUpdates) {
  const Data data = smooth_data(100000, 2, 1, 31);
  auto c = exact_config(UpdateMode::kCholesky, 1.0, 1e-1);
  c.budget = 30;
  pggpm::gp::SparseOnlineGP<1, 1, 1> gp(c);
  feed(gp, data.X, data.Y);
  ReferenceKernel kernel(c.kernel.signal_variance, c.kernel.length_scales, 2);
  const auto ref =
      projected_posterior(kernel, data.X.cast<LD>(), data.Y.cast<LD>(), 30, c.noise_variance, VecL::Zero(1), false);
  expect_matches(gp, ref, ref.mu, ref.sigma, smooth_data(20, 2, 1, 32).X, 1e-8);
}

TEST(SparseOnlineGPProjected, DiscardKeepsOnlyTheBasisSamples) {
  const Data data = smooth_data(100, 3, 1, 41);
  auto c = exact_config(UpdateMode::kCholesky);
  c.budget = 20;
  c.non_novel = NonNovelPolicy::kDiscard;
  pggpm::gp::SparseOnlineGP<2, 1, 1> gp(c);
  feed(gp, data.X, data.Y);
  EXPECT_EQ(gp.stats().discarded, 80u);
  ReferenceKernel kernel(c.kernel.signal_variance, c.kernel.length_scales, 3);
  ExactGP exact(kernel, data.X.topRows(20), data.Y.topRows(20), c.noise_variance, Eigen::VectorXd::Zero(1));
  expect_matches(gp, exact, exact.posterior_mean(), exact.posterior_covariance(), smooth_data(10, 3, 1, 42).X, 1e-8);
}

// ---------------------------------------------------------------------------------------
// Deletion: after a removal the posterior over the remaining basis is the marginal of
// the posterior before it, and the removed point is the one with the smallest
// ‖K⁻¹(μ − f0)‖²_i / (K⁻¹)_ii, both computed here from the exact GP.

void check_replacement(UpdateMode mode) {
  const Data data = smooth_data(31, 3, 2, 51);
  auto c = exact_config(mode, 1.2, 2e-2);
  c.budget = 30;
  c.budget_full = BudgetPolicy::kReplace;
  pggpm::gp::SparseOnlineGP<2, 1, 2> gp(c);
  feed(gp, data.X, data.Y, 0, 30);
  ASSERT_EQ(gp.size(), 30);
  typename decltype(gp)::Input x = data.X.row(30).transpose();
  typename decltype(gp)::Output y = data.Y.row(30).transpose();
  ASSERT_EQ(gp.add(x, y).outcome, AddOutcome::kReplaced);
  ASSERT_EQ(gp.size(), 30);

  ReferenceKernel kernel(c.kernel.signal_variance, c.kernel.length_scales, 3);
  ExactGP exact(kernel, data.X, data.Y, c.noise_variance, Eigen::VectorXd::Zero(2));
  const MatL alpha = exact.K.llt().solve(exact.posterior_mean());
  const MatL Kinv = exact.K.llt().solve(MatL::Identity(31, 31));
  Eigen::Index removed = 0;
  LD best = std::numeric_limits<LD>::infinity();
  for (Eigen::Index i = 0; i < 31; ++i) {
    const LD score = alpha.row(i).squaredNorm() / Kinv(i, i);
    if (score < best) best = score, removed = i;
  }
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < 31; ++i)
    if (i != removed) keep.push_back(i);
  const MatL mu_all = exact.posterior_mean(), sigma_all = exact.posterior_covariance();
  MatL B(30, 3), mu(30, 2), sigma(30, 30);
  for (Eigen::Index a = 0; a < 30; ++a) {
    B.row(a) = data.X.row(keep[a]).cast<LD>();
    mu.row(a) = mu_all.row(keep[a]);
    for (Eigen::Index b = 0; b < 30; ++b) sigma(a, b) = sigma_all(keep[a], keep[b]);
  }
  EXPECT_LE(max_abs_diff(gp.basis(), B), 0.0) << "removed the wrong point (expected " << removed << ")";
  BasisPosterior ref(kernel, B, mu, sigma, VecL::Zero(2));
  expect_matches(gp, ref, mu, sigma, smooth_data(15, 3, 2, 52).X, 1e-8);
}

TEST(SparseOnlineGPDeletion, RobustRemovalIsTheExactMarginal) { check_replacement(UpdateMode::kCholesky); }
TEST(SparseOnlineGPDeletion, PaperRemovalIsTheExactMarginal) { check_replacement(UpdateMode::kRecursiveInverse); }

TEST(SparseOnlineGPDeletion, ManyReplacementsKeepTheFactorExact) {
  const auto data = pendulum_like(3000, 61);
  SparseOnlineGPConfig c;
  c.kernel.length_scales = Eigen::VectorXd::Constant(1, 1.0);
  c.novelty_threshold = 1e-3;
  c.budget = 60;
  c.budget_full = BudgetPolicy::kReplace;
  c.drift_check_interval = 0;
  pggpm::gp::SparseOnlineGP<3, 1> gp(c);
  feed(gp, data.X, data.Y);
  EXPECT_GT(gp.stats().replaced, 500u);
  EXPECT_LT(gp.check_drift(), 1e-12);
  // L still factors K + jI of the current basis, and diag(K⁻¹) is still right.
  ReferenceKernel kernel(1.0, c.kernel.length_scales, 4);
  const MatL Kinv = kernel.gram(gp.basis()).llt().solve(MatL::Identity(gp.size(), gp.size()));
  EXPECT_LT(rel_diff(gp.inverse_gram(), Kinv), 1e-8);
  // The model is a valid Gaussian: Σ is positive semi-definite.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(gp.posterior_covariance());
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-10);
}

// ---------------------------------------------------------------------------------------
// Outcomes, validation, guards

TEST(SparseOnlineGPPolicy, DuplicateInputIsDependentEvenWithNuZero) {
  auto c = exact_config(UpdateMode::kCholesky);
  pggpm::gp::SparseOnlineGP<1, 1, 1> gp(c);
  const Eigen::Vector2d x(0.3, -0.2);
  EXPECT_EQ(gp.add(x, Eigen::Matrix<double, 1, 1>(1.0)).outcome, AddOutcome::kAdded);
  EXPECT_EQ(gp.add(x, Eigen::Matrix<double, 1, 1>(1.2)).outcome, AddOutcome::kProjected);
  EXPECT_EQ(gp.size(), 1);
  // Two observations of one value: the exact GP with the point twice.
  ReferenceKernel kernel(c.kernel.signal_variance, c.kernel.length_scales, 2);
  Eigen::MatrixXd X(2, 2), Y(2, 1);
  X << 0.3, -0.2, 0.3, -0.2;
  Y << 1.0, 1.2;
  ExactGP exact(kernel, X, Y, c.noise_variance, Eigen::VectorXd::Zero(1));
  Eigen::Matrix<double, 1, 1> m;
  gp.predict(Eigen::Vector2d(0.1, 0.1), m);
  EXPECT_NEAR(m[0], static_cast<double>(exact.mean(Eigen::Vector2d(0.1, 0.1))[0]), 1e-10);
}

TEST(SparseOnlineGPPolicy, NoveltyThresholdAndBudgetStop) {
  const auto data = pendulum_like(500, 71);
  SparseOnlineGPConfig c;
  c.novelty_threshold = 1e-4;
  pggpm::gp::SparseOnlineGP<3, 1> gp(c);
  feed(gp, data.X, data.Y);
  const auto& s = gp.stats();
  EXPECT_EQ(s.updates, 500u);
  EXPECT_EQ(s.added + s.projected, 500u);
  EXPECT_EQ(static_cast<Eigen::Index>(s.added), gp.size());
  EXPECT_GT(gp.size(), 10);
  EXPECT_LT(gp.size(), 200);  // l = 7 on raw inputs keeps few points
  c.budget = 5;
  pggpm::gp::SparseOnlineGP<3, 1> small(c);
  feed(small, data.X, data.Y);
  EXPECT_EQ(small.size(), 5);
}

TEST(SparseOnlineGPPolicy, RejectsBadInputAndConfig) {
  pggpm::gp::SparseOnlineGP<3, 1> gp;
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  x[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)gp.add(x, Eigen::Vector3d::Zero()), pggpm::Error);
  pggpm::gp::SparseOnlineGP<Dyn, Dyn, Dyn> dyn(SparseOnlineGPConfig{}, 3, 1, 3);
  EXPECT_THROW((void)dyn.add(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)), pggpm::Error);
  auto expect_bad = [](auto mutate, const char* needle) {
    SparseOnlineGPConfig c;
    mutate(c);
    try {
      pggpm::gp::SparseOnlineGP<3, 1> bad(c);
      ADD_FAILURE() << "accepted config, expected '" << needle << "'";
    } catch (const pggpm::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_bad([](auto& c) { c.noise_variance = 0; }, "noise_variance");
  expect_bad([](auto& c) { c.novelty_threshold = 1.0; }, "novelty_threshold");
  expect_bad([](auto& c) { c.budget = 0; }, "budget");
  expect_bad([](auto& c) { c.jitter = -1; }, "jitter");
  expect_bad([](auto& c) { c.kernel.length_scales = Eigen::VectorXd::Constant(3, 1.0); }, "length-scales");
  expect_bad([](auto& c) { c.kernel.signal_variance = -1; }, "signal_variance");
  EXPECT_THROW((pggpm::gp::SparseOnlineGP<3, 1>(SparseOnlineGPConfig{}, 2, 1, 3)), pggpm::Error);
  pggpm::gp::SparseOnlineGP<3, 1> filled;
  ASSERT_EQ(filled.add(Eigen::Vector4d::Zero(), Eigen::Vector3d::Zero()).outcome, AddOutcome::kAdded);
  EXPECT_THROW(filled.set_prior_mean(Eigen::Vector3d::Ones()), pggpm::Error);
}

using pggpm::test::expect_error;

TEST(SparseOnlineGPPolicy, RefusesTargetsBeyondTheArithmeticsRangeAndKeepsTheRestFinite) {
  pggpm::gp::SparseOnlineGP<3, 1> gp;
  const Eigen::Vector4d x(0.1, -0.2, 0.3, 0.4);
  expect_error([&] { (void)gp.add(x, Eigen::Vector3d(0.0, 1e305, 0.0)); }, {"target[1]", "scale the targets"});
  EXPECT_EQ(gp.stats().updates, 0u);
  EXPECT_EQ(gp.size(), 0);
  // Just inside the bound, and for float: the update and the predictions stay finite.
  const double big = 0.99 * pggpm::gp::SparseOnlineGP<3, 1>::max_target_magnitude();
  ASSERT_EQ(gp.add(x, Eigen::Vector3d(big, -big, 1.0)).outcome, AddOutcome::kAdded);
  ASSERT_EQ(gp.add(Eigen::Vector4d(0.2, -0.2, 0.3, 0.4), Eigen::Vector3d(-big, big, 1.0)).outcome, AddOutcome::kAdded);
  Eigen::Vector3d mean;
  const double v = gp.predict(Eigen::Vector4d(0.15, -0.2, 0.3, 0.4), mean);
  EXPECT_TRUE(mean.allFinite() && std::isfinite(v)) << mean.transpose();
  pggpm::gp::SparseOnlineGP<1, 1, 1, float> single;
  expect_error([&] { (void)single.add(Eigen::Vector2f(0, 0), Eigen::Matrix<float, 1, 1>(1e20f)); }, {"target[0]"});
  // The prior mean has the same bound.
  expect_error([&] { gp.reset(), gp.set_prior_mean(Eigen::Vector3d(1e300, 0, 0)); }, {"prior mean"});
}

TEST(SparseOnlineGPPolicy, BudgetIsBoundedByTheMemoryItNeedsBeforeAllocating) {
  SparseOnlineGPConfig c;
  c.budget = 100000;  // 2 × 80 GB of K⁻¹ and Σ
  expect_error([&] { pggpm::gp::SparseOnlineGP<3, 1> gp(c); },
               {"budget 100000 would need 149.0 GiB", "limit is 8 GiB"});
  using Huge = pggpm::gp::SparseOnlineGP<Dyn, Dyn, Dyn>;
  expect_error([&] { Huge gp(SparseOnlineGPConfig{}, 3, 1, 100000); }, {"output 100000", "exceed the limit"});
}

// A failed allocation (here: below the model-size bound but above the process's address
// space limit) is reported as a pggpm::Error naming the model's size.
[[noreturn]] void allocate_beyond_the_address_space_limit() {
  rlimit limit{};
  getrlimit(RLIMIT_AS, &limit);
  limit.rlim_cur = rlim_t(1) << 30;  // 1 GiB of address space
  setrlimit(RLIMIT_AS, &limit);
  SparseOnlineGPConfig c;
  c.budget = 20000;  // 6 GiB
  try {
    pggpm::gp::SparseOnlineGP<3, 1> gp(c);
  } catch (const pggpm::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    std::exit(3);
  }
  std::exit(0);
}

TEST(SparseOnlineGPPolicy, FailedAllocationBecomesAnError) {
  if (PGGPM_TEST_UNDER_ASAN) GTEST_SKIP() << "AddressSanitizer reserves the address space this test limits";
  EXPECT_EXIT(allocate_beyond_the_address_space_limit(), ::testing::ExitedWithCode(3),
              "out of memory allocating a model of budget 20000");
}

// ---------------------------------------------------------------------------------------
// Save / load

template <class GP>
GP trained(UpdateMode mode, BudgetPolicy policy) {
  const auto data = pendulum_like(300, 81);
  SparseOnlineGPConfig c;
  c.kernel.length_scales = (Eigen::VectorXd(4) << 1.0, 1.0, 4.0, 2.0).finished();
  c.novelty_threshold = 1e-3;
  c.budget = 40;
  c.jitter = 1e-9;
  c.mode = mode;
  c.budget_full = policy;
  c.drift_check_interval = 50;
  GP gp(c, 3, 1, 3);
  gp.set_prior_mean(Eigen::Vector3d(0.1, 0.2, 0.3).cast<typename GP::Scalar>());
  feed(gp, data.X, data.Y);
  return gp;
}

TEST(SparseOnlineGPSave, RoundTripsExactlyAndContinuesIdentically) {
  for (auto mode : {UpdateMode::kCholesky, UpdateMode::kRecursiveInverse}) {
    auto gp = trained<pggpm::gp::SparseOnlineGP<3, 1>>(mode, BudgetPolicy::kReplace);
    const std::string rec = pggpm::gp::save(gp);
    pggpm::gp::SparseOnlineGP<3, 1> back;
    pggpm::gp::load(back, rec);
    EXPECT_EQ(pggpm::gp::save(back), rec);
    EXPECT_EQ(back.size(), gp.size());
    const auto more = pendulum_like(100, 82);
    for (Eigen::Index i = 0; i < 100; ++i) {
      const Eigen::Vector4d x = more.X.row(i).transpose();
      const Eigen::Vector3d y = more.Y.row(i).transpose();
      const auto a_result = gp.add(x, y), b_result = back.add(x, y);
      EXPECT_EQ(a_result.outcome, b_result.outcome);
      EXPECT_EQ(a_result.refactorization, b_result.refactorization);
      Eigen::Vector3d a, b;
      EXPECT_EQ(gp.predict(x, a), back.predict(x, b));
      EXPECT_EQ(a, b);
    }
    EXPECT_EQ(pggpm::gp::save(gp), pggpm::gp::save(back));
  }
}

TEST(SparseOnlineGPSave, FileRoundTripWithDynamicDimensions) {
  auto gp = trained<pggpm::gp::SparseOnlineGP<Dyn, Dyn, Dyn>>(UpdateMode::kCholesky, BudgetPolicy::kStop);
  const std::string path = ::testing::TempDir() + "pggpm_gp_test.sogp";
  pggpm::gp::save_file(gp, path);
  pggpm::gp::SparseOnlineGP<Dyn, Dyn, Dyn> back(SparseOnlineGPConfig{}, 3, 1, 3);
  pggpm::gp::load_file(back, path);
  EXPECT_EQ(pggpm::gp::save(back), pggpm::gp::save(gp));
  std::remove(path.c_str());
}

void expect_refused(const std::string& rec, const std::string& needle) {
  pggpm::gp::SparseOnlineGP<3, 1> target;
  try {
    pggpm::gp::load(target, rec);
    ADD_FAILURE() << "accepted; expected an error containing '" << needle << "'";
  } catch (const pggpm::Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  EXPECT_EQ(target.size(), 0);  // a refused record leaves the model untouched
}

TEST(SparseOnlineGPSave, RefusesTruncatedCorruptAndMismatchedRecords) {
  const std::string good =
      pggpm::gp::save(trained<pggpm::gp::SparseOnlineGP<3, 1>>(UpdateMode::kCholesky, BudgetPolicy::kStop));
  std::string magic = good;
  magic[1] = 'X';
  expect_refused(magic, "wrong magic");
  std::string version = good;
  version[12] = 7;
  expect_refused(version, "unsupported version");
  expect_refused(good.substr(0, good.size() / 2), "size mismatch");
  expect_refused(good.substr(0, 12), "truncated");
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x04;
  expect_refused(flipped, "checksum");
  // Another record type and other dimensions / scalar types.
  pggpm::gp::SparseOnlineGP<3, 1, 1> reward;
  expect_refused(pggpm::gp::save(reward), "dimensions");
  pggpm::gp::SparseOnlineGP<3, 1, 3, float> single;
  expect_refused(pggpm::gp::save(single), "bytes wide");
  pggpm::io::BinaryWriter other("NETW", 1);
  expect_refused(other.finish(), "wrong record type");
}

// Rewrites the checksum after a payload edit, so that only the edited field is wrong.
std::string with_checksum(std::string rec) {
  const std::uint64_t h = pggpm::io::fnv1a64(rec.data(), rec.size() - 8);
  std::memcpy(&rec[rec.size() - 8], &h, 8);
  return rec;
}

// Offsets in a "SOGP" record of trained(): header 24 bytes; dimensions 3 × 8, scalar
// width 1, α 8, length-scales (8 + 8 + 1 + 4 × 8), σn², jitter, ν (3 × 8); then the budget.
constexpr std::size_t kBudgetAt = 24 + 24 + 1 + 8 + 49 + 24;
// budget, 3 policies + 1 flag, drift interval and tolerance, m, counter, jitter, 8 stats,
// then the prior mean's matrix header (17).
constexpr std::size_t kPriorMeanAt = kBudgetAt + 8 + 4 + 16 + 8 + 8 + 8 + 64 + 17;

double stored_double(const std::string& rec, std::size_t at) {
  double v;
  std::memcpy(&v, &rec[at], 8);
  return v;
}

TEST(SparseOnlineGPSave, RefusesPoisonedRecords) {
  const auto gp = trained<pggpm::gp::SparseOnlineGP<3, 1>>(UpdateMode::kCholesky, BudgetPolicy::kStop);
  const std::string good = pggpm::gp::save(gp);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  ASSERT_EQ(stored_double(good, kPriorMeanAt), 0.1) << "record layout changed";
  const std::size_t basis_at = kPriorMeanAt + 24 + 17;
  ASSERT_EQ(stored_double(good, basis_at), gp.basis()(0, 0)) << "record layout changed";
  const std::size_t mean_at = basis_at + 32 * std::size_t(gp.size()) + 17;
  auto poison = [&](std::size_t at, double value) {
    std::string rec = good;
    std::memcpy(&rec[at], &value, 8);
    return with_checksum(rec);
  };
  expect_refused(poison(kPriorMeanAt + 8, nan), "stored prior mean holds a non-finite value");
  expect_refused(poison(basis_at + 8, inf), "stored basis points holds a non-finite value");
  expect_refused(poison(mean_at, inf), "stored posterior mean holds a non-finite value");
  expect_refused(poison(good.size() - 16, nan), "stored inverse diagonal holds a non-finite value");
}

TEST(SparseOnlineGPSave, RefusesARecordWhoseBudgetWouldNeedTooMuchMemory) {
  const auto gp = trained<pggpm::gp::SparseOnlineGP<3, 1>>(UpdateMode::kCholesky, BudgetPolicy::kStop);
  std::string rec = pggpm::gp::save(gp);
  const std::size_t at = kBudgetAt;
  std::int64_t budget = 0;
  std::memcpy(&budget, &rec[at], 8);
  ASSERT_EQ(budget, 40) << "record layout changed";
  budget = 100000;
  std::memcpy(&rec[at], &budget, 8);
  expect_refused(with_checksum(rec), "budget 100000 would need");
}

// An automatic refactorisation that fails is reported in add()'s result. The record's
// basis is edited so that two basis points coincide: K is singular, and the recursive
// inverse (which adds no jitter) cannot be rebuilt from it at the next drift check.
TEST(SparseOnlineGPStress, AFailedAutomaticRefactorisationIsReported) {
  const auto gp = trained<pggpm::gp::SparseOnlineGP<3, 1>>(UpdateMode::kRecursiveInverse, BudgetPolicy::kStop);
  std::string rec = pggpm::gp::save(gp);
  const std::size_t basis_at = kPriorMeanAt + 24 + 17, m = std::size_t(gp.size());
  ASSERT_EQ(stored_double(rec, basis_at), gp.basis()(0, 0)) << "record layout changed";
  for (std::size_t d = 0; d < 4; ++d) std::memcpy(&rec[basis_at + 8 * (d * m + 1)], &rec[basis_at + 8 * d * m], 8);
  pggpm::gp::SparseOnlineGP<3, 1> broken;
  pggpm::gp::load(broken, with_checksum(rec));
  const auto more = pendulum_like(60, 83);  // the drift check runs every 50 adds
  int failed = 0, succeeded = 0;
  for (Eigen::Index i = 0; i < 60; ++i) {
    const auto r = broken.add(more.X.row(i).transpose(), more.Y.row(i).transpose());
    failed += r.refactorization == pggpm::gp::Refactorization::kFailed;
    succeeded += r.refactorization == pggpm::gp::Refactorization::kSucceeded;
  }
  EXPECT_EQ(failed, 1);
  EXPECT_EQ(succeeded, 0);
  // A model loaded from the unedited record stays usable.
  pggpm::gp::SparseOnlineGP<3, 1> intact;
  pggpm::gp::load(intact, pggpm::gp::save(gp));
  int intact_failed = 0;
  for (Eigen::Index i = 0; i < 60; ++i)
    intact_failed += intact.add(more.X.row(i).transpose(), more.Y.row(i).transpose()).refactorization_failed();
  EXPECT_EQ(intact_failed, 0);
}

}  // namespace
