// SPDX-License-Identifier: MIT
#pragma once
// Independent dense references for the GP tests, in long double: an exact batch GP, the
// prediction implied by a posterior over basis values, and the closed forms of the
// projected (DTC / FITC-like) posteriors. Nothing here uses pggpm's GP code.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "pggpm/core/rng.hpp"

namespace pggpm::test {

using LD = long double;
using MatL = Eigen::Matrix<LD, Eigen::Dynamic, Eigen::Dynamic>;
using VecL = Eigen::Matrix<LD, Eigen::Dynamic, 1>;

/// α·exp(−½ Σ (a_d − b_d)²/l_d²) written out independently of gp/kernel.hpp.
struct ReferenceKernel {
  LD alpha = 1;
  VecL length_scales;  // one per input dimension

  ReferenceKernel(double a, const Eigen::VectorXd& ls, Eigen::Index dim) : alpha(a), length_scales(dim) {
    for (Eigen::Index d = 0; d < dim; ++d) length_scales[d] = ls.size() == 1 ? ls[0] : ls[d];
  }
  template <class A, class B>
  LD operator()(const A& a, const B& b) const {
    LD r2 = 0;
    for (Eigen::Index d = 0; d < length_scales.size(); ++d) {
      const LD t = (static_cast<LD>(a[d]) - static_cast<LD>(b[d])) / length_scales[d];
      r2 += t * t;
    }
    return alpha * std::exp(-r2 / 2);
  }
  /// Rows of X are points.
  template <class X>
  MatL gram(const X& x) const {
    MatL K(x.rows(), x.rows());
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      for (Eigen::Index j = 0; j < x.rows(); ++j) K(i, j) = (*this)(x.row(i), x.row(j));
    return K;
  }
  template <class X, class P>
  VecL column(const X& x, const P& p) const {
    VecL k(x.rows());
    for (Eigen::Index i = 0; i < x.rows(); ++i) k[i] = (*this)(x.row(i), p);
    return k;
  }
};

/// Exact GP with constant prior mean f0 on N points (rows of X), targets Y (N × D).
struct ExactGP {
  ReferenceKernel kernel;
  MatL X, Y;  // Y already minus f0
  VecL f0;
  MatL weights;  // (K + σ²I)⁻¹ (Y − f0)
  Eigen::LLT<MatL> llt;
  MatL K;

  template <class XM, class YM, class F0>
  ExactGP(const ReferenceKernel& k, const XM& x, const YM& y, double noise, const F0& prior)
      : kernel(k), X(x.template cast<LD>()), Y(y.template cast<LD>()), f0(prior.template cast<LD>()) {
    Y.rowwise() -= f0.transpose();
    K = kernel.gram(X);
    MatL A = K;
    A.diagonal().array() += static_cast<LD>(noise);
    llt.compute(A);
    weights = llt.solve(Y);
  }
  MatL posterior_mean() const {
    MatL mu = K * weights;
    mu.rowwise() += f0.transpose();
    return mu;
  }
  MatL posterior_covariance() const { return K - K * llt.solve(K); }
  template <class P>
  VecL mean(const P& p) const {
    VecL out = weights.transpose() * kernel.column(X, p);
    return out + f0;
  }
  template <class P>
  LD latent_variance(const P& p) const {
    const VecL k = kernel.column(X, p);
    return kernel.alpha - k.dot(llt.solve(k));
  }
};

/// Prediction implied by a Gaussian posterior N(mu, sigma) over the values at basis B:
/// mean f0 + kᵀK⁻¹(mu − f0), latent variance k** − kᵀK⁻¹k + kᵀK⁻¹ΣK⁻¹k.
struct BasisPosterior {
  ReferenceKernel kernel;
  MatL B, mu, sigma;
  VecL f0;
  Eigen::LLT<MatL> llt;

  BasisPosterior(const ReferenceKernel& k, MatL basis, MatL m, MatL s, VecL prior)
      : kernel(k), B(std::move(basis)), mu(std::move(m)), sigma(std::move(s)), f0(std::move(prior)) {
    llt.compute(kernel.gram(B));
  }
  template <class P>
  VecL mean(const P& p) const {
    const VecL q = llt.solve(kernel.column(B, p));
    MatL centred = mu;
    centred.rowwise() -= f0.transpose();
    VecL out = centred.transpose() * q;
    return out + f0;
  }
  template <class P>
  LD latent_variance(const P& p) const {
    const VecL k = kernel.column(B, p);
    const VecL q = llt.solve(k);
    return kernel.alpha - q.dot(k) + q.dot(sigma * q);
  }
};

/// Closed form of the projected updates: basis = the first m points (each observed as
/// y_i = f_i + ε); every later point t observed as y_t = q_tᵀf_X + ε_t with
/// q_t = K⁻¹k_t and var(ε_t) = σ² (+ δ_t² when `residual`). Information form.
inline BasisPosterior projected_posterior(const ReferenceKernel& kernel, const MatL& X, const MatL& Y, Eigen::Index m,
                                          double noise, const VecL& f0, bool residual) {
  const MatL B = X.topRows(m);
  const MatL K = kernel.gram(B);
  Eigen::LLT<MatL> kllt(K);
  const Eigen::Index D = Y.cols();
  MatL Lambda = MatL::Identity(m, m) / static_cast<LD>(noise);
  MatL b = (Y.topRows(m).rowwise() - f0.transpose()) / static_cast<LD>(noise);
  for (Eigen::Index t = m; t < X.rows(); ++t) {
    const VecL k = kernel.column(B, X.row(t));
    const VecL q = kllt.solve(k);
    LD s = static_cast<LD>(noise);
    if (residual) s += std::max<LD>(kernel.alpha - q.dot(k), 0);
    Lambda += q * q.transpose() / s;
    for (Eigen::Index d = 0; d < D; ++d) b.col(d) += q * (Y(t, d) - f0[d]) / s;
  }
  // Σ = (K⁻¹ + Λ)⁻¹ = K (I + ΛK)⁻¹, μ − f0 = Σ b.
  MatL Kinv = kllt.solve(MatL::Identity(m, m));
  MatL P = Kinv + Lambda;
  MatL sigma = P.llt().solve(MatL::Identity(m, m));
  MatL mu = sigma * b;
  mu.rowwise() += f0.transpose();
  return BasisPosterior(kernel, B, mu, sigma, f0);
}

template <class A, class B>
LD max_abs_diff(const A& a, const B& b) {
  return (a.template cast<LD>() - b.template cast<LD>()).cwiseAbs().maxCoeff();
}
/// max|a − b| / max|b| (b the reference).
template <class A, class B>
LD rel_diff(const A& a, const B& b) {
  const LD scale = b.template cast<LD>().cwiseAbs().maxCoeff();
  return max_abs_diff(a, b) / (scale > 0 ? scale : LD(1));
}

inline LD condition_number(const MatL& K) {
  Eigen::SelfAdjointEigenSolver<MatL> es(K, Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff() / es.eigenvalues().minCoeff();
}

/// Pendulum-like data without the environment: x = [cos θ, sin θ, θ̇, u] drawn from
/// Pendulum-v1's ranges, y = the next observation by gymnasium's step formula.
struct PendulumLikeData {
  Eigen::MatrixXd X;  // N × 4
  Eigen::MatrixXd Y;  // N × 3
};
inline PendulumLikeData pendulum_like(Eigen::Index n, std::uint64_t seed, double speed = 8.0) {
  Pcg64 rng(seed);
  PendulumLikeData d{Eigen::MatrixXd(n, 4), Eigen::MatrixXd(n, 3)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const double th = rng.uniform(-M_PI, M_PI), thd = rng.uniform(-speed, speed), u = rng.uniform(-2, 2);
    double thd2 = thd + (3 * 10.0 / 2 * std::sin(th) + 3.0 * u) * 0.05;
    thd2 = std::min(8.0, std::max(-8.0, thd2));
    const double th2 = th + thd2 * 0.05;
    d.X.row(i) << std::cos(th), std::sin(th), thd, u;
    d.Y.row(i) << std::cos(th2), std::sin(th2), thd2;
  }
  return d;
}

}  // namespace pggpm::test
