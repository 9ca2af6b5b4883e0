// SPDX-License-Identifier: MIT
#pragma once
// BasisPosterior: what a SparseOnlineGP (gp/sparse_online_gp.hpp) knows at its basis and
// the update rules that change it (docs/spec.md §4.3–4.5). It holds the m basis points X,
// the posterior N(μ, Σ) of the latent values there (μ stored as μ − f0, Σ as its lower
// triangle), K⁻¹ in one of its two representations (gp/detail/gram_inverse.hpp) and the
// weights α = K⁻¹(μ − f0) of the predictive mean, refreshed lazily. Its rules:
//
//   grow()     a novel sample joins the basis: one Kalman step on [f_X; f(x)] (paper eqs.
//              17b, 17c) and K⁻¹ bordered (eq. 18), §4.3;
//   project()  Csató & Opper's projected update f(x) ≈ qᵀf_X, the basis unchanged, §4.4;
//   remove()   basis point j marginalised out, and lowest_score_index(), the point whose
//              removal changes the predictive mean least, ‖α_i‖² / (K⁻¹)_ii, §4.5.
//
// It knows no kernel, budget or policy: SparseOnlineGP computes k, q = K⁻¹k (in q_) and
// δ² and decides which rule applies. The updates refuse (return false, nothing changed)
// a sample that would move μ − f0 beyond max_target_magnitude(), the bound the records
// keep (gp/sparse_online_gp_io.hpp). O(m²) each, allocation-free.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "pggpm/core/assert.hpp"
#include "pggpm/gp/detail/cholesky.hpp"
#include "pggpm/gp/detail/gram_inverse.hpp"

namespace pggpm::gp::detail {

/// The input dimension of x = [s; a] (Eigen::Dynamic if either part's is).
constexpr int joined_dim(int state_dim, int action_dim) {
  return (state_dim == Eigen::Dynamic || action_dim == Eigen::Dynamic) ? Eigen::Dynamic : state_dim + action_dim;
}
/// The most basis points a model of MaxBudget holds at once: the budget and one
/// transient slot for BudgetPolicy::kReplace.
constexpr int basis_capacity(int max_budget) { return max_budget == Eigen::Dynamic ? Eigen::Dynamic : max_budget + 1; }

/// Capacity is the most basis points ever held at once (budget + 1, Eigen::Dynamic for
/// heap storage sized at allocate()).
template <class Scalar, int InputDim, int OutputDim, int Capacity>
struct BasisPosterior {
  using StoredVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, Eigen::ColMajor, Capacity, 1>;
  using StoredMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, Capacity, Capacity>;
  using StoredBasis = Eigen::Matrix<Scalar, Eigen::Dynamic, InputDim, Eigen::ColMajor, Capacity, InputDim>;
  using StoredMean = Eigen::Matrix<Scalar, Eigen::Dynamic, OutputDim, Eigen::ColMajor, Capacity, OutputDim>;
  using Input = Eigen::Matrix<Scalar, InputDim, 1>;
  using Output = Eigen::Matrix<Scalar, OutputDim, 1>;

  /// The largest |y − f0| a target entry, and |μ − f0| an entry of the mean, may have:
  /// √(largest Scalar).
  static Scalar max_target_magnitude() { return std::sqrt(std::numeric_limits<Scalar>::max()); }

  /// Sizes every buffer for `cap` basis points of `d` inputs and `D` outputs (allocates
  /// when Capacity is dynamic; may throw std::bad_alloc).
  void allocate_posterior(Eigen::Index cap, Eigen::Index d, Eigen::Index D, UpdateMode mode, bool track_diagonal,
                          Scalar jitter) {
    basis_.setZero(cap, d);
    mean_.setZero(cap, D);
    alpha_.setZero(cap, D);
    // Σ and the factor are read only in the lower triangle of their leading m × m
    // block, which grow() writes row by row: leaving the capacity unwritten keeps
    // construction from touching (page-faulting) (budget + 1)² entries twice that a
    // model may never use.
    cov_.resize(cap, cap);
    inverse_.allocate(cap, mode, track_diagonal, jitter);
    k_.setZero(cap);
    c_.setZero(cap);
    h_.setZero(cap);
    q_.setZero(cap);
    pc_.setZero(cap);
    prior_mean_.setZero(D);
    yhat_.setZero(D);
    err_.setZero(D);
  }

  auto cov(Eigen::Index m) { return cov_.topLeftCorner(m, m); }
  auto cov(Eigen::Index m) const { return cov_.topLeftCorner(m, m); }

  // Grows the basis by x (docs/spec.md §4.3): k_ holds k, q_ q = K⁻¹k, c_ the
  // representation's solve scratch.
  // False (and nothing changed) if the update would take μ − f0 beyond the bound.
  [[nodiscard]] bool grow(const Eigen::Ref<const Input>& x, const Eigen::Ref<const Output>& y, Scalar delta2,
                          Scalar pivot) {
    const Eigen::Index m = size_;
    auto q = q_.head(m);
    auto h = h_.head(m);
    // ŷ − f0 = qᵀ(μ − f0), h = Σq, c = δ² + qᵀh, σy² = c + σn².
    yhat_.noalias() = mean_.topRows(m).transpose() * q;
    const Scalar qh = covariance_along(m, q, h);
    const Scalar c = std::max(delta2, Scalar(0)) + qh;
    const Scalar sy2 = c + noise_;
    err_ = (y - prior_mean_ - yhat_) / sy2;
    if (!mean_update_fits(m, h) || !within_mean_bound((yhat_ + c * err_).cwiseAbs().maxCoeff())) return false;
    // μ ← [μ; ŷ] + [h; c] eᵀ/σy²  (17b);  Σ ← [[Σ, h], [hᵀ, c]] − [h; c][h; c]ᵀ/σy²  (17c).
    mean_.topRows(m).noalias() += h * err_.transpose();
    mean_.row(m) = (yhat_ + c * err_).transpose();
    cov(m).template selfadjointView<Eigen::Lower>().rankUpdate(h, -Scalar(1) / sy2);
    cov_.row(m).head(m) = h.transpose() * (noise_ / sy2);
    cov_(m, m) = c * noise_ / sy2;
    inverse_.append(m, c_.head(m), q, delta2, pivot);
    basis_.row(m) = x.transpose();
    ++size_;
    alpha_fresh_ = false;
    return true;
  }

  // Projected update (Csató & Opper): f(x) ≈ qᵀf_X with q = K⁻¹k in q_; `residual` (δ²
  // or 0) is added to the observation variance.
  [[nodiscard]] bool project(const Eigen::Ref<const Output>& y, Scalar residual) {
    const Eigen::Index m = size_;
    auto q = q_.head(m);
    auto h = h_.head(m);
    yhat_.noalias() = mean_.topRows(m).transpose() * q;
    const Scalar sy2 = covariance_along(m, q, h) + residual + noise_;
    err_ = (y - prior_mean_ - yhat_) / sy2;
    if (!mean_update_fits(m, h)) return false;
    mean_.topRows(m).noalias() += h * err_.transpose();
    cov(m).template selfadjointView<Eigen::Lower>().rankUpdate(h, -Scalar(1) / sy2);
    alpha_fresh_ = false;
    return true;
  }

  // h = Σq and qᵀΣq (≥ 0), for grow() and project(). Σ is a covariance, but rounding over
  // many downdates Σ − hhᵀ/σy² with a small noise variance can leave it indefinite; every
  // further update then amplifies that (σy² falls below qᵀΣq + σn²) until μ overflows
  // (docs/spec.md §4.4). So when qᵀΣq, or a diagonal entry of Σ, is negative beyond
  // rounding, Σ is repaired first (repair_covariance()) and h recomputed. O(m²).
  template <class Q, class H>
  Scalar covariance_along(Eigen::Index m, const Q& q, H& h) {
    if (m == 0) return Scalar(0);
    h.noalias() = cov(m).template selfadjointView<Eigen::Lower>() * q;
    Scalar qh = q.dot(h);
    const auto diagonal = cov(m).diagonal();
    const Scalar scale = diagonal.cwiseAbs().maxCoeff();
    const Scalar tolerance = 8 * kEpsilon * static_cast<Scalar>(m) * scale;
    if (!(qh >= -tolerance * q.squaredNorm()) || !(diagonal.minCoeff() >= -tolerance)) {
      repair_covariance(m);
      ++covariance_repairs_;
      h.noalias() = cov(m).template selfadjointView<Eigen::Lower>() * q;
      qh = q.dot(h);
    }
    return std::max(qh, Scalar(0));
  }

  // Σ ← L D₊ Lᵀ: the LDLᵀ factorisation of Σ's lower triangle with its negative pivots
  // set to 0 (and their columns of L), multiplied back: a positive semi-definite Σ that
  // keeps every direction the factorisation found non-negative. In place in Σ's lower
  // triangle (L below the diagonal, D on it), then back column by column from the last
  // (column j of L D Lᵀ reads only columns ≤ j), with pc_ as the column's scratch.
  // O(m³), allocation-free; μ is not touched.
  void repair_covariance(Eigen::Index m) {
    auto S = cov(m);
    for (Eigen::Index j = 0; j < m; ++j) {
      Scalar d = S(j, j);
      for (Eigen::Index k = 0; k < j; ++k) d -= S(j, k) * S(j, k) * S(k, k);
      if (!(d > 0)) d = 0;
      S(j, j) = d;
      for (Eigen::Index i = j + 1; i < m; ++i) {
        Scalar v = S(i, j);
        for (Eigen::Index k = 0; k < j; ++k) v -= S(i, k) * S(j, k) * S(k, k);
        S(i, j) = d > 0 ? v / d : Scalar(0);
      }
    }
    auto column = pc_.head(m);
    for (Eigen::Index j = m - 1; j >= 0; --j) {
      for (Eigen::Index i = j; i < m; ++i) {
        Scalar v = (i == j ? Scalar(1) : S(i, j)) * S(j, j);  // k = j: L_ij d_j (L_jj = 1)
        for (Eigen::Index k = 0; k < j; ++k) v += S(i, k) * S(k, k) * S(j, k);
        column[i] = v;
      }
      for (Eigen::Index i = j; i < m; ++i) S(i, j) = column[i];
    }
    alpha_fresh_ = false;
  }

  // |v| within the bound on μ − f0 (max_target_magnitude(), less a few ε for the
  // rounding of the update that follows); false for NaN.
  static bool within_mean_bound(Scalar v) { return v <= max_target_magnitude() * (1 - 8 * kEpsilon); }
  static constexpr Scalar kEpsilon = std::numeric_limits<Scalar>::epsilon();

  // Whether μ + h eᵀ (e in err_) stays within the bound, before it is applied. O(mD).
  template <class H>
  bool mean_update_fits(Eigen::Index m, const H& h) const {
    for (Eigen::Index d = 0; d < mean_.cols(); ++d)
      for (Eigen::Index i = 0; i < m; ++i)
        if (!within_mean_bound(std::abs(mean_(i, d) + h[i] * err_[d]))) return false;
    return true;
  }

  // Smallest ‖α_i‖² / (K⁻¹)_ii (the RKHS norm of the mean change removing i makes).
  Eigen::Index lowest_score_index() const {
    refresh_alpha();
    Eigen::Index best = 0;
    Scalar best_score = std::numeric_limits<Scalar>::infinity();
    for (Eigen::Index i = 0; i < size_; ++i) {
      const Scalar score = alpha_.row(i).squaredNorm() / inverse_.inverse_diagonal(i);
      if (score < best_score) {
        best_score = score;
        best = i;
      }
    }
    return best;
  }

  // α = K⁻¹(μ − f0), one output at a time (vector solves never allocate).
  void refresh_alpha() const {
    if (alpha_fresh_) return;
    const Eigen::Index m = size_;
    auto c = pc_.head(m);
    for (Eigen::Index d = 0; d < mean_.cols(); ++d) {
      auto a = alpha_.col(d).head(m);
      inverse_.solve(mean_.col(d).head(m), c, a);
    }
    alpha_fresh_ = true;
  }

  // Removes basis point j by marginalising it out of the posterior (docs/spec.md §4.5).
  void remove(Eigen::Index j) {
    const Eigen::Index m = size_;
    PGGPM_ASSERT(j >= 0 && j < m);
    inverse_.remove(m, j);
    drop_index_lower(cov_, m, j);
    for (Eigen::Index d = 0; d < mean_.cols(); ++d) drop_index(mean_.col(d), m, j);
    for (Eigen::Index d = 0; d < basis_.cols(); ++d) drop_index(basis_.col(d), m, j);
    --size_;
    alpha_fresh_ = false;
  }

  Eigen::Index size_ = 0;
  Scalar noise_ = 0;
  Output prior_mean_;
  StoredBasis basis_;                      // cap × d
  StoredMean mean_;                        // μ − f0                                   (cap × D)
  StoredMatrix cov_;                       // Σ (lower triangle, cap × cap)
  GramInverse<Scalar, Capacity> inverse_;  // K⁻¹ as L or Q (cap × cap)
  StoredVector k_, c_, h_, q_;             // add(): k, the solve's scratch, Σq, q = K⁻¹k
  mutable StoredVector pc_;                // the solve's scratch of refresh_alpha() and predict()
  mutable Output yhat_, err_;
  mutable StoredMean alpha_;  // K⁻¹(μ − f0), valid while alpha_fresh_
  mutable bool alpha_fresh_ = true;
  std::uint64_t covariance_repairs_ = 0;  // repair_covariance() calls (not in the records)
};

}  // namespace pggpm::gp::detail
