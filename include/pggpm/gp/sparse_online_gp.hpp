// SPDX-License-Identifier: MIT
#pragma once
// SparseOnlineGP: a budgeted sparse online Gaussian process (paper Sec. III, Algorithm 1;
// docs/spec.md §4; Csató & Opper 2002) learning D outputs of an input x = [s; a] one sample
// at a time, in memory fixed at construction and O(m²) time per update (m = basis size),
// independent of D: all outputs share one kernel, one basis and one covariance.
//
// The posterior over the latent values at the basis points X is p(f_X | D) = N(μ, Σ),
// with prior N(f0, K). Both update modes update (μ, Σ) exactly as docs/spec.md §4.3–4.4
// state (eqs. 17b, 17c; Csató & Opper's projected update); they differ only in how they
// hold K⁻¹ (UpdateMode, docs/spec.md §4.7; gp/detail/gram_inverse.hpp):
//
// kCholesky (default). A Cholesky factor L Lᵀ = K + jitter·I instead of K⁻¹: pivots are
//   guarded (a pivot below 8(m+1)·ε·(α + jitter) marks the sample dependent); the ALD
//   test uses the noise-free residual δ² = k** − kᵀ(K + jI)⁻¹k (never δ² + jitter);
//   jitter never enters μ or Σ; Σ is stored as its lower triangle, so it stays
//   symmetric; a periodic drift check (‖(LLᵀ − K − jI)v‖ on a probe) refactorises L from
//   the basis, raising the jitter ×10 if the fresh factorisation fails. The Σ update is
//   a Kalman step Σ − Σq qᵀΣ / (qᵀΣq + σn²), positive semi-definite for any q, so
//   rounding in q (which grows with cond(K)) changes which functional is conditioned on,
//   by ε·cond(K), but never breaks the posterior. (The natural parameters C = K⁻¹ΣK⁻¹ −
//   K⁻¹ of Csató & Opper were tried and rejected: their projected update s = Ck + K⁻¹k
//   cancels and turned C indefinite within 2000 pendulum samples at ν = 1e-8.)
//
// kRecursiveInverse. The paper's form: Q = K⁻¹ by the plain rank-one recursion (eq. 18)
//   and q = Qk. Its error grows with cond(K) (tests/gp/test_sparse_online_gp.cpp, the
//   stress test, shows it on pendulum data). The drift check, if enabled, re-inverts K in place. Unlike Algorithm
//   1 line 6 (μ1 = y, Σ1 = k**), the first sample uses the same Bayesian update as every
//   other one.
//
// Predictive mean f0 + kᵀα with α = K⁻¹(μ − f0) (m × D), refreshed lazily (O(m²D)) by
// the first prediction after an update, so a mean costs O(m(d + D)); the latent variance
// k** − kᵀK⁻¹k + qᵀΣq costs O(m²).
//
// A sample is novel when δ² ≥ ν (eq. 19). Novel samples grow the basis while it is below
// the budget. Other samples are discarded (the paper) or used without growing the basis
// (NonNovelPolicy::kProject: f(x) ≈ qᵀf_X, σy² = qᵀΣq + σn² [+ δ²]). When the budget is
// full, a novel sample is either treated as non-novel (BudgetPolicy::kStop) or added and
// then the basis point with the smallest score ‖α_i‖² / (K⁻¹)_ii removed (kReplace).
// Removal marginalises the posterior (docs/spec.md §4.5): μ, Σ lose row/column i
// and K⁻¹ its Schur complement; the score is the squared RKHS norm of the change this
// makes to the predictive mean.
//
// Targets: every entry of y − f0 must stay below √(largest Scalar) in magnitude (about
// 1.3e154 for double, 1.8e19 for float); larger targets would overflow the update's
// products and are refused (scale them, gp/scaling.hpp). The posterior mean μ − f0 is
// kept within the same bound: a sample whose update would move it beyond is refused
// too (checked before anything changes), so that the records' loaders can hold every
// model to it.
//
// Threading: predict() is const but writes per-object scratch buffers and the α cache;
// do not call it concurrently on one object (copy the model per thread). Nothing
// allocates after construction except the accessors returning matrices.
//
// Storage: MaxBudget = Eigen::Dynamic (default) sizes the buffers at construction from
// the budget (heap). A fixed MaxBudget (with fixed dimensions) holds them inside the
// object, and the constructor from SparseOnlineGPSettings and a kernel takes no heap
// either: the embedded form, e.g. SparseOnlineGP<3, 1, 3, float, 64>. This header needs
// no I/O and no exceptions; records (save/load) are in gp/sparse_online_gp_io.hpp.
//
// The parts: this class chooses what happens to a sample (novelty, budget, policies),
// checks inputs, predicts and keeps K⁻¹ accurate (drift check, refactorisation); the
// posterior at the basis and the update rules of §4.3–4.5 that change it are
// gp/detail/basis_posterior.hpp; the two representations of K⁻¹ are
// gp/detail/gram_inverse.hpp.
//
// Scalar may be float; accuracy then follows float's ε (tests use small, well-scaled
// problems), and the pivot guard rejects more samples.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <new>
#include <type_traits>

#include "pggpm/core/assert.hpp"
#include "pggpm/gp/batch_predict_workspace.hpp"
#include "pggpm/gp/detail/basis_posterior.hpp"
#include "pggpm/gp/detail/cholesky.hpp"
#include "pggpm/gp/detail/gram_inverse.hpp"
#include "pggpm/gp/kernel.hpp"
#include "pggpm/gp/sparse_online_gp_config.hpp"

namespace pggpm::gp {

namespace detail {
template <class GP>
struct SparseOnlineGPRecord;  // gp/sparse_online_gp_io.hpp
}

template <int StateDim, int ActionDim, int OutputDim = StateDim, class Scalar_ = double, int MaxBudget = Eigen::Dynamic>
class SparseOnlineGP : private detail::BasisPosterior<Scalar_, detail::joined_dim(StateDim, ActionDim), OutputDim,
                                                      detail::basis_capacity(MaxBudget)> {
  using Posterior = detail::BasisPosterior<Scalar_, detail::joined_dim(StateDim, ActionDim), OutputDim,
                                           detail::basis_capacity(MaxBudget)>;

 public:
  using Scalar = Scalar_;
  static_assert(std::is_floating_point_v<Scalar>, "SparseOnlineGP needs a floating-point scalar");
  static constexpr int kInputDim = detail::joined_dim(StateDim, ActionDim);
  static constexpr int kMaxBudget = MaxBudget;
  static_assert(MaxBudget == Eigen::Dynamic ||
                    (MaxBudget >= 1 && kInputDim != Eigen::Dynamic && OutputDim != Eigen::Dynamic),
                "a fixed MaxBudget needs fixed dimensions");
  using Kernel = SquaredExponentialKernel<kInputDim, Scalar>;
  using Input = Eigen::Matrix<Scalar, kInputDim, 1>;
  using State = Eigen::Matrix<Scalar, StateDim, 1>;
  using Action = Eigen::Matrix<Scalar, ActionDim, 1>;
  using Output = Eigen::Matrix<Scalar, OutputDim, 1>;
  using InputBatch = Eigen::Matrix<Scalar, kInputDim, Eigen::Dynamic>;   // one input per column
  using OutputBatch = Eigen::Matrix<Scalar, OutputDim, Eigen::Dynamic>;  // one output per column
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using BasisMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, kInputDim>;  // one point per row
  using MeanMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, OutputDim>;   // one output per column

  /// Dimensions that are Eigen::Dynamic in the type must be given here.
  explicit SparseOnlineGP(const SparseOnlineGPConfig& config = {}, Eigen::Index state_dim = StateDim,
                          Eigen::Index action_dim = ActionDim, Eigen::Index output_dim = OutputDim)
      : SparseOnlineGP(config, Kernel(config.kernel, checked_input_dim(state_dim, action_dim, output_dim)), state_dim,
                       action_dim, output_dim) {}

  /// From the settings and a kernel. With a fixed MaxBudget and fixed dimensions
  /// nothing here touches the heap: the embedded form, e.g.
  ///   SparseOnlineGPSettings s;  s.budget = 64;
  ///   SparseOnlineGP<3, 1, 3, float, 64> gp(s, {1.0, Eigen::Matrix<double, 1, 1>(7.0)});
  SparseOnlineGP(const SparseOnlineGPSettings& settings, const Kernel& kernel, Eigen::Index state_dim = StateDim,
                 Eigen::Index action_dim = ActionDim, Eigen::Index output_dim = OutputDim)
      : settings_(settings), kernel_(kernel) {
    const Eigen::Index d = checked_input_dim(state_dim, action_dim, output_dim);
    PGGPM_ENSURE(kernel.input_dim() == d, "SparseOnlineGP: the kernel has %lld inputs, the model %lld",
                 static_cast<long long>(kernel.input_dim()), static_cast<long long>(d));
    settings.validate(kernel.signal_variance_parameter(), d, output_dim, sizeof(Scalar));
    PGGPM_ENSURE(MaxBudget == Eigen::Dynamic || settings.budget <= MaxBudget,
                 "SparseOnlineGP: budget %lld exceeds this type's fixed capacity of %d basis points",
                 static_cast<long long>(settings.budget), MaxBudget);
    state_dim_ = state_dim;
    action_dim_ = action_dim;
    output_dim_ = output_dim;
    allocate();
  }

  // ---------------------------------------------------------------------------------
  // Learning

  /// Incorporates one sample (x = [s; a], y). O(m²), allocation-free. The result says
  /// what happened to the sample and whether an automatic refactorisation (after the
  /// periodic drift check) ran and succeeded.
  [[nodiscard]] AddResult add(const Eigen::Ref<const Input>& x, const Eigen::Ref<const Output>& y) {
    validate_sample(x, y);
    const Eigen::Index m = size_;
    auto k = k_.head(m);
    kernel_.column(basis_.topRows(m), x, k);
    const Scalar kss = kernel_.diagonal();

    // Novelty δ² (eq. 19) and q = K⁻¹k (in q_); c_ holds the representation's L⁻¹k.
    auto c = c_.head(m);
    auto q = q_.head(m);
    const Scalar delta2 = m == 0 ? kss : kss - inverse_.solve(k, c, q);
    const Scalar pivot = inverse_.pivot(delta2);
    const bool novel = delta2 >= static_cast<Scalar>(settings_.novelty_threshold) && pivot > pivot_floor(m);

    AddResult result;
    if (novel && (m < settings_.budget || settings_.budget_full == BudgetPolicy::kReplace)) {
      if (!grow(x, y, delta2, pivot)) refuse_mean_beyond_bound();
      if (size_ > settings_.budget) {
        remove(lowest_score_index());
        result.outcome = AddOutcome::kReplaced;
        ++stats_.replaced;
      } else {
        result.outcome = AddOutcome::kAdded;
        ++stats_.added;
      }
    } else if (settings_.non_novel == NonNovelPolicy::kProject && m > 0) {
      const Scalar residual = settings_.projected_residual ? std::max(delta2, Scalar(0)) : Scalar(0);
      if (!this->project(y, residual)) refuse_mean_beyond_bound();
      result.outcome = AddOutcome::kProjected;
      ++stats_.projected;
    } else {
      result.outcome = AddOutcome::kDiscarded;
      ++stats_.discarded;
    }
    ++stats_.updates;
    if (settings_.drift_check_interval > 0 && ++since_check_ >= settings_.drift_check_interval) {
      since_check_ = 0;
      if (check_drift() > settings_.drift_tolerance)
        result.refactorization = refactorize() ? Refactorization::kSucceeded : Refactorization::kFailed;
    }
    return result;
  }

  /// add() with the input given as its state and action parts.
  [[nodiscard]] AddResult add(const Eigen::Ref<const State>& s, const Eigen::Ref<const Action>& a,
                              const Eigen::Ref<const Output>& y) {
    join(s, a, xin_);
    return add(xin_, y);
  }

  /// add() over the columns of xs / ys in order. Returns the number of automatic
  /// refactorisations that failed (0 when the model stayed usable).
  [[nodiscard]] Eigen::Index add_batch(const Eigen::Ref<const InputBatch>& xs,
                                       const Eigen::Ref<const OutputBatch>& ys) {
    PGGPM_ENSURE(xs.cols() == ys.cols(), "SparseOnlineGP::add_batch: %lld inputs but %lld targets",
                 static_cast<long long>(xs.cols()), static_cast<long long>(ys.cols()));
    Eigen::Index failed = 0;
    for (Eigen::Index i = 0; i < xs.cols(); ++i) failed += add(xs.col(i), ys.col(i)).refactorization_failed() ? 1 : 0;
    return failed;
  }

  /// The checks add() makes before it changes anything: dimensions, finite input and
  /// target, and a target scale the arithmetic can hold. Fails with PGGPM_ENSURE.
  void validate_sample(const Eigen::Ref<const Input>& x, const Eigen::Ref<const Output>& y) const {
    PGGPM_ENSURE(x.size() == input_dim() && y.size() == output_dim(),
                 "SparseOnlineGP::add: input has %lld entries (expected %lld), target %lld (expected %lld)",
                 static_cast<long long>(x.size()), static_cast<long long>(input_dim()),
                 static_cast<long long>(y.size()), static_cast<long long>(output_dim()));
    PGGPM_ENSURE(x.allFinite() && y.allFinite(), "SparseOnlineGP::add: non-finite input or target");
    for (Eigen::Index i = 0; i < y.size(); ++i)
      PGGPM_ENSURE(std::abs(y[i] - prior_mean_[i]) <= max_target_magnitude(),
                   "SparseOnlineGP::add: target[%lld] = %g is %g from the prior mean; the model's arithmetic holds "
                   "at most %g (scale the targets)",
                   static_cast<long long>(i), static_cast<double>(y[i]),
                   static_cast<double>(std::abs(y[i] - prior_mean_[i])), static_cast<double>(max_target_magnitude()));
  }

  /// The largest |y − f0| a target entry may have: √(largest Scalar).
  using Posterior::max_target_magnitude;

  /// Forgets every sample (keeps configuration, prior mean and capacity).
  void reset() {
    size_ = 0;
    alpha_fresh_ = true;
    since_check_ = 0;
    stats_ = {};
    inverse_.set_jitter(static_cast<Scalar>(settings_.jitter));
  }

  /// Constant prior mean f0 per output (0 by default). Only while the model is empty.
  void set_prior_mean(const Eigen::Ref<const Output>& f0) {
    PGGPM_ENSURE(size_ == 0, "SparseOnlineGP::set_prior_mean: the model already holds %lld basis points",
                 static_cast<long long>(size_));
    PGGPM_ENSURE(f0.size() == output_dim() && f0.allFinite() && f0.cwiseAbs().maxCoeff() <= max_target_magnitude(),
                 "SparseOnlineGP::set_prior_mean: bad prior mean (%lld entries, expected %lld, each finite and at "
                 "most %g in magnitude)",
                 static_cast<long long>(f0.size()), static_cast<long long>(output_dim()),
                 static_cast<double>(max_target_magnitude()));
    prior_mean_ = f0;
  }

  // ---------------------------------------------------------------------------------
  // Prediction (allocation-free; see the threading note at the top)

  /// Writes the predictive mean at x into `mean` and returns the latent variance
  /// (add noise_variance() for the observation variance).
  Scalar predict(const Eigen::Ref<const Input>& x, Eigen::Ref<Output> mean) const {
    PGGPM_ENSURE(x.size() == input_dim() && mean.size() == output_dim(),
                 "SparseOnlineGP::predict: input has %lld entries (expected %lld), mean %lld (expected %lld)",
                 static_cast<long long>(x.size()), static_cast<long long>(input_dim()),
                 static_cast<long long>(mean.size()), static_cast<long long>(output_dim()));
    return predict_unchecked(x, mean, true);
  }

  /// predict() with the input given as its state and action parts.
  template <class S, class A, std::enable_if_t<S::ColsAtCompileTime == 1 && A::ColsAtCompileTime == 1, int> = 0>
  Scalar predict(const Eigen::MatrixBase<S>& s, const Eigen::MatrixBase<A>& a, Eigen::Ref<Output> mean) const {
    join(s, a, xtmp_);
    return predict(xtmp_, mean);
  }

  /// The predictive mean at one input, O(m(d + D)) once α is fresh.
  Output predict_mean(const Eigen::Ref<const Input>& x) const {
    PGGPM_ENSURE(x.size() == input_dim(), "SparseOnlineGP::predict_mean: input has %lld entries (expected %lld)",
                 static_cast<long long>(x.size()), static_cast<long long>(input_dim()));
    Output mean(output_dim());
    predict_unchecked(x, mean, false);
    return mean;
  }

  /// Mean and latent variance for the inputs in the columns of xs.
  void predict(const Eigen::Ref<const InputBatch>& xs, Eigen::Ref<OutputBatch> means,
               Eigen::Ref<Vector> latent_variances) const {
    check_batch(xs, means);
    PGGPM_ENSURE(latent_variances.size() == xs.cols(), "SparseOnlineGP::predict: %lld variances for %lld inputs",
                 static_cast<long long>(latent_variances.size()), static_cast<long long>(xs.cols()));
    for (Eigen::Index i = 0; i < xs.cols(); ++i) latent_variances[i] = predict_unchecked(xs.col(i), means.col(i), true);
  }

  /// predict() for the columns of xs, w = ws.block() inputs at a time (docs/spec.md §4.6,
  /// batched): the means input by input, equal to predict()'s bit for bit; the variances
  /// of a block of 4 or more inputs through level-3 products, K⁻¹K* (two triangular solves, or one symmetric
  /// product in kRecursiveInverse) and Σ(K⁻¹K*), which read each m × m matrix once per
  /// block instead of once per input. O(m²) per input still; equal to predict()'s within
  /// rounding (tests/gp/test_batch_predict.cpp). Allocation-free given a workspace for
  /// at least size() basis points (gp/batch_predict_workspace.hpp).
  void predict_batch(const Eigen::Ref<const InputBatch>& xs, Eigen::Ref<OutputBatch> means,
                     Eigen::Ref<Vector> latent_variances, BatchPredictWorkspace<Scalar>& ws) const {
    check_batch(xs, means);
    PGGPM_ENSURE(latent_variances.size() == xs.cols(), "SparseOnlineGP::predict: %lld variances for %lld inputs",
                 static_cast<long long>(latent_variances.size()), static_cast<long long>(xs.cols()));
    const Eigen::Index m = size_;
    PGGPM_ENSURE(ws.max_basis() >= m,
                 "SparseOnlineGP::predict_batch: the workspace holds %lld basis points, the model %lld",
                 static_cast<long long>(ws.max_basis()), static_cast<long long>(m));
    const Scalar kss = kernel_.diagonal();
    if (m > 0) refresh_alpha();
    for (Eigen::Index begin = 0; begin < xs.cols(); begin += ws.block()) {
      const Eigen::Index w = std::min(ws.block(), xs.cols() - begin);
      // The prior (no basis yet), or packing the m × m matrices for so few inputs would
      // cost more than it saves: input by input.
      if (m == 0 || w < kMinLevel3Block) {
        for (Eigen::Index j = begin; j < begin + w; ++j)
          latent_variances[j] = predict_unchecked(xs.col(j), means.col(j), true);
        continue;
      }
      auto K = ws.kernel_block(m, w);
      auto Q = ws.solved_block(m, w);
      auto v = latent_variances.segment(begin, w);
      for (Eigen::Index j = 0; j < w; ++j) {
        mean_at(xs.col(begin + j), means.col(begin + j));
        K.col(j) = pk_.head(m);
      }
      inverse_.solve_block(K, Q, v, ws.blocking());  // Q = K⁻¹K*, v_j = k_jᵀK⁻¹k_j
      K.setZero();
      detail::add_symmetric_product(cov(m), Q, K, ws.blocking());  // ΣQ (K* no longer needed)
      for (Eigen::Index j = 0; j < w; ++j)
        v[j] = std::max(kss - v[j], Scalar(0)) + std::max(Q.col(j).dot(K.col(j)), Scalar(0));
    }
  }

  /// Means only: O(m(d + D)) per input after one O(m²D) refresh of α following an update.
  void predict_mean(const Eigen::Ref<const InputBatch>& xs, Eigen::Ref<OutputBatch> means) const {
    check_batch(xs, means);
    for (Eigen::Index i = 0; i < xs.cols(); ++i) predict_unchecked(xs.col(i), means.col(i), false);
  }

  // ---------------------------------------------------------------------------------
  // Numerics

  /// Relative drift of the inverse representation, probed with a fixed vector v:
  /// kCholesky ‖(LLᵀ − K − jI)v‖∞ / (α‖v‖₁), kRecursiveInverse ‖QKv − v‖∞ / ‖v‖∞.
  /// O(m²·d), no allocation.
  double check_drift() {
    ++stats_.drift_checks;
    const Eigen::Index m = size_;
    if (m == 0) return stats_.last_drift = 0.0;
    auto v = q_.head(m);
    for (Eigen::Index i = 0; i < m; ++i) v[i] = Scalar(1) + Scalar(i % 7) / Scalar(7);
    auto kv = h_.head(m);
    multiply_by_k(v, kv);
    return stats_.last_drift = inverse_.drift(v, kv, kernel_.diagonal());
  }

  /// Recomputes the inverse representation from the basis points: kCholesky, L from
  /// K + jI (raising the jitter ×10, at most 6 times, if K + jI is numerically not
  /// positive definite); kRecursiveInverse, Q = K⁻¹ in place. O(m³), allocation-free. μ
  /// and Σ are never touched. Returns false if even the largest jitter failed (the
  /// factor is then not usable: reset() or load() the model).
  bool refactorize() {
    ++stats_.refactorizations;
    const Eigen::Index m = size_;
    if (m == 0) return true;
    for (int attempt = 0; attempt < 7; ++attempt) {
      fill_gram_lower(m);
      if (inverse_.factorize(m, kernel_.diagonal())) {
        alpha_fresh_ = false;
        return true;
      }
      inverse_.raise_jitter(kernel_.diagonal());
    }
    return false;
  }

  // ---------------------------------------------------------------------------------
  // State

  Eigen::Index size() const { return size_; }
  Eigen::Index budget() const { return settings_.budget; }
  Eigen::Index input_dim() const { return state_dim_ + action_dim_; }
  Eigen::Index state_dim() const { return state_dim_; }
  Eigen::Index action_dim() const { return action_dim_; }
  Eigen::Index output_dim() const { return output_dim_; }
  bool empty() const { return size_ == 0; }
  /// The configuration (allocates its length-scale vector; settings() does not).
  SparseOnlineGPConfig config() const {
    SparseOnlineGPConfig c;
    static_cast<SparseOnlineGPSettings&>(c) = settings_;
    c.kernel = kernel_.config();
    return c;
  }
  const SparseOnlineGPSettings& settings() const { return settings_; }
  const Kernel& kernel() const { return kernel_; }
  const SparseOnlineGPStats& stats() const { return stats_; }
  /// How often an update found Σ indefinite and repaired it first (this object's life;
  /// not in the records: gp/detail/basis_posterior.hpp, docs/spec.md §4.4).
  std::uint64_t covariance_repairs() const { return Posterior::covariance_repairs_; }
  Scalar noise_variance() const { return noise_; }
  /// The jitter in use (config().jitter unless a refactorisation had to raise it).
  Scalar jitter() const { return inverse_.jitter(); }
  const Output& prior_mean() const { return prior_mean_; }

  /// Basis points, one per row, in insertion order (removals close the gap).
  auto basis() const { return basis_.topRows(size_); }

  /// Posterior mean μ of the latent values at the basis points (m × D).
  MeanMatrix posterior_mean() const {
    MeanMatrix mu = mean_.topRows(size_);
    mu.rowwise() += prior_mean_.transpose();
    return mu;
  }

  /// Posterior covariance Σ of the latent values at the basis points (m × m).
  Matrix posterior_covariance() const {
    const Eigen::Index m = size_;
    Matrix sigma = cov(m).template selfadjointView<Eigen::Lower>();
    return sigma;
  }

  /// K⁻¹(μ − f0) (m × D): the weights of the predictive mean f0 + kᵀ·weights.
  MeanMatrix weights() const {
    refresh_alpha();
    return alpha_.topRows(size_);
  }

  /// K⁻¹ as this model holds it (kCholesky: (LLᵀ)⁻¹ = (K + jI)⁻¹; kRecursiveInverse: Q).
  Matrix inverse_gram() const {
    Matrix inv;
    inverse_.inverse(size_, inv);
    return inv;
  }

 private:
  template <class GP>
  friend struct detail::SparseOnlineGPRecord;

  using StoredVector = typename Posterior::StoredVector;
  // The posterior at the basis and its update rules (gp/detail/basis_posterior.hpp).
  using Posterior::alpha_, Posterior::alpha_fresh_, Posterior::basis_, Posterior::c_, Posterior::cov_, Posterior::h_,
      Posterior::inverse_, Posterior::k_, Posterior::mean_, Posterior::noise_, Posterior::pc_, Posterior::prior_mean_,
      Posterior::q_, Posterior::size_;
  using Posterior::cov, Posterior::grow, Posterior::lowest_score_index, Posterior::refresh_alpha, Posterior::remove;

  // Bounds the dimensions before anything is sized from them; returns the input's.
  static Eigen::Index checked_input_dim(Eigen::Index sd, Eigen::Index ad, Eigen::Index od) {
    PGGPM_ENSURE(sd >= 1 && (StateDim == Eigen::Dynamic || sd == StateDim) && ad >= 0 &&
                     (ActionDim == Eigen::Dynamic || ad == ActionDim) && od >= 1 &&
                     (OutputDim == Eigen::Dynamic || od == OutputDim),
                 "SparseOnlineGP: dimensions (state %lld, action %lld, output %lld) do not fit the type (%d, %d, %d)",
                 static_cast<long long>(sd), static_cast<long long>(ad), static_cast<long long>(od), StateDim,
                 ActionDim, OutputDim);
    constexpr Eigen::Index kMax = SparseOnlineGPSettings::kMaxDim;
    PGGPM_ENSURE(sd <= kMax && ad <= kMax && od <= kMax,
                 "SparseOnlineGP: dimensions (state %lld, action %lld, output %lld) exceed the limit of %lld each",
                 static_cast<long long>(sd), static_cast<long long>(ad), static_cast<long long>(od),
                 static_cast<long long>(kMax));
    return sd + ad;
  }

  void allocate() {
    const SparseOnlineGPSettings& config = settings_;
    const Eigen::Index cap = config.budget + 1;  // one transient slot for kReplace
    const Eigen::Index d = input_dim();
#if PGGPM_HAS_EXCEPTIONS
    try {
#endif
      this->allocate_posterior(cap, d, output_dim_, config.mode,
                               config.mode == UpdateMode::kCholesky && config.budget_full == BudgetPolicy::kReplace,
                               static_cast<Scalar>(config.jitter));
      pk_.setZero(cap);
      pq_.setZero(cap);
      xtmp_.setZero(d);
      xin_.setZero(d);
#if PGGPM_HAS_EXCEPTIONS
    } catch (const std::bad_alloc&) {
      PGGPM_ENSURE(false, "SparseOnlineGP: out of memory allocating a model of budget %lld (%.1f MiB)",
                   static_cast<long long>(config.budget),
                   SparseOnlineGPConfig::memory_bytes(static_cast<double>(config.budget), static_cast<double>(d),
                                                      static_cast<double>(output_dim_), sizeof(Scalar)) /
                       (1024.0 * 1024));
    }
#endif
    noise_ = static_cast<Scalar>(config.noise_variance);
  }

  Scalar pivot_floor(Eigen::Index m) const { return detail::pivot_floor(m, kernel_.diagonal() + inverse_.jitter()); }

  // x = [s; a] into a contiguous input.
  template <class S, class A>
  void join(const S& s, const A& a, Input& x) const {
    PGGPM_ENSURE(s.size() == state_dim() && a.size() == action_dim(),
                 "SparseOnlineGP: state has %lld entries (expected %lld), action %lld (expected %lld)",
                 static_cast<long long>(s.size()), static_cast<long long>(state_dim()),
                 static_cast<long long>(a.size()), static_cast<long long>(action_dim()));
    x.head(state_dim_) = s.template cast<Scalar>();
    x.tail(action_dim_) = a.template cast<Scalar>();
  }

  // add()'s refusal of a sample whose update would take μ − f0 beyond the bound the
  // records keep (gp/sparse_online_gp_io.hpp); nothing has changed.
  [[noreturn]] void refuse_mean_beyond_bound() const {
    PGGPM_ENSURE(false,
                 "SparseOnlineGP::add: the sample would move the posterior mean beyond %g from the prior mean (scale "
                 "the targets)",
                 static_cast<double>(max_target_magnitude()));
    std::abort();
  }

  // predict_batch() takes blocks narrower than this input by input (Eigen's level-3
  // kernels work on 4 columns at a time; docs/measurements.md §9).
  static constexpr Eigen::Index kMinLevel3Block = 4;

  // The mean at x (α fresh, m > 0); leaves k(X, x) in pk_.
  void mean_at(const Eigen::Ref<const Input>& x, Eigen::Ref<Output> mean) const {
    auto k = pk_.head(size_);
    kernel_.column(basis_.topRows(size_), x, k);
    mean.noalias() = alpha_.topRows(size_).transpose() * k;
    mean += prior_mean_;
  }

  Scalar predict_unchecked(const Eigen::Ref<const Input>& x, Eigen::Ref<Output> mean, bool variance) const {
    const Eigen::Index m = size_;
    const Scalar kss = kernel_.diagonal();
    if (m == 0) {
      mean = prior_mean_;
      return kss;
    }
    refresh_alpha();
    mean_at(x, mean);
    if (!variance) return 0;
    auto k = pk_.head(m);
    // k** − kᵀK⁻¹k + qᵀΣq with q = K⁻¹k.
    auto c = pc_.head(m);
    auto q = pq_.head(m);
    const Scalar explained = inverse_.solve(k, c, q);
    k.noalias() = cov(m).template selfadjointView<Eigen::Lower>() * q;  // Σq (k no longer needed)
    return std::max(kss - explained, Scalar(0)) + std::max(q.dot(k), Scalar(0));
  }

  void check_batch(const Eigen::Ref<const InputBatch>& xs, const Eigen::Ref<OutputBatch>& means) const {
    PGGPM_ENSURE(xs.rows() == input_dim() && means.rows() == output_dim() && means.cols() == xs.cols(),
                 "SparseOnlineGP::predict: inputs %lldx%lld, means %lldx%lld (expected %lldxB and %lldxB)",
                 static_cast<long long>(xs.rows()), static_cast<long long>(xs.cols()),
                 static_cast<long long>(means.rows()), static_cast<long long>(means.cols()),
                 static_cast<long long>(input_dim()), static_cast<long long>(output_dim()));
  }

  // out = K v, row by row from the basis (no m × m storage).
  template <class V, class Out>
  void multiply_by_k(const V& v, Out& out) {
    const Eigen::Index m = size_;
    auto col = pk_.head(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      xtmp_ = basis_.row(i).transpose();
      kernel_.column(basis_.topRows(m), xtmp_, col);
      out[i] = col.dot(v);
    }
  }

  // Lower triangle of the representation's buffer ← K (from the basis points).
  void fill_gram_lower(Eigen::Index m) {
    auto& lower = inverse_.lower();
    for (Eigen::Index j = 0; j < m; ++j) {
      auto col = pk_.head(m);
      xtmp_ = basis_.row(j).transpose();
      kernel_.column(basis_.topRows(m), xtmp_, col);
      lower.col(j).segment(j, m - j) = col.tail(m - j);
    }
  }

  SparseOnlineGPSettings settings_;
  Kernel kernel_;
  Eigen::Index state_dim_ = 0, action_dim_ = 0, output_dim_ = 0;
  Eigen::Index since_check_ = 0;
  SparseOnlineGPStats stats_;
  mutable StoredVector pk_, pq_;  // predict(): k, q
  mutable Input xtmp_;            // a basis row or a joined [s; a] as a contiguous input
  Input xin_;                     // add(s, a, y)'s joined input
};

}  // namespace pggpm::gp
