#pragma once
// SparseOnlineGP: a budgeted sparse online Gaussian process (paper Sec. III, Algorithm 1;
// SPEC.md §1; Csató & Opper 2002) learning D outputs of an input x = [s; a] one sample
// at a time, in memory fixed at construction and O(m²) time per update (m = basis size),
// independent of D: all outputs share one kernel, one basis and one covariance.
//
// The posterior over the latent values at the basis points X is p(f_X | D) = N(μ, Σ),
// with prior N(f0, K). Both modes update (μ, Σ) exactly as SPEC §1 states (eqs. 17b,
// 17c; Csató & Opper's projected update); they differ in how they hold K⁻¹ (UpdateMode):
//
// kRobust (default). A Cholesky factor L Lᵀ = K + jitter·I instead of K⁻¹:
//   q = K⁻¹k by two triangular solves; appends are backward-stable; pivots are guarded
//   (a pivot below 8(m+1)·ε·(α + jitter) marks the sample dependent); the ALD test uses
//   the noise-free residual δ² = k** − kᵀ(K + jI)⁻¹k (never δ² + jitter); jitter never
//   enters μ or Σ; Σ is stored as its lower triangle, so it stays symmetric; a periodic
//   drift check (‖(LLᵀ − K − jI)v‖ on a probe) refactorises L from the basis, raising the
//   jitter ×10 if the fresh factorisation fails. The Σ update is a Kalman step
//   Σ − Σq qᵀΣ / (qᵀΣq + σn²), positive semi-definite for any q, so rounding in q
//   (which grows with cond(K)) changes which functional is conditioned on, by ε·cond(K),
//   but never breaks the posterior. (The natural parameters C = K⁻¹ΣK⁻¹ − K⁻¹ of Csató &
//   Opper were tried and rejected: their projected update s = Ck + K⁻¹k cancels and
//   turned C indefinite within 2000 pendulum samples at ν = 1e-8.)
//
// kPaper. The paper's form: Q = K⁻¹ by the plain rank-one recursion (eq. 18) and
//   q = Qk. Its error grows with cond(K) (facts.md §5.3: ‖K⁻¹K − I‖ ≈ 8e2 at ν = 1e-6 on
//   pendulum data). The drift check, if enabled, re-inverts K in place. Unlike Algorithm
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
// Removal marginalises the posterior (SPEC §1.5): μ, Σ lose row/column i and K⁻¹ its
// Schur complement; the score is the squared RKHS norm of the change this makes to the
// predictive mean.
//
// Threading: predict() is const but writes per-object scratch buffers and the α cache;
// do not call it concurrently on one object (copy the model per thread). Nothing
// allocates after construction except load() and the accessors returning matrices.
//
// Scalar may be float; accuracy then follows float's ε (tests use small, well-scaled
// problems), and the pivot guard rejects more samples.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

#include "pggpm/core/assert.hpp"
#include "pggpm/gp/kernel.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/io/file.hpp"

namespace pggpm::gp {

enum class UpdateMode : std::uint8_t {
  kRobust = 0,  ///< (μ, Σ) + guarded Cholesky factor of K + jitter·I (default)
  kPaper = 1,   ///< (μ, Σ) + the rank-one K⁻¹ recursion of the paper (eqs. 17, 18)
};
enum class NonNovelPolicy : std::uint8_t {
  kProject = 0,  ///< Csató & Opper: update (μ, Σ) without growing the basis (default)
  kDiscard = 1,  ///< the paper (Algorithm 1, line 12)
};
enum class BudgetPolicy : std::uint8_t {
  kStop = 0,     ///< stop growing; novel samples are handled as non-novel (default)
  kReplace = 1,  ///< add, then remove the basis point with the smallest score
};
enum class AddOutcome : std::uint8_t {
  kAdded = 0,      ///< the basis grew by the sample
  kProjected = 1,  ///< used without growing the basis
  kDiscarded = 2,  ///< ignored
  kReplaced = 3,   ///< added, then a basis point (possibly the new one) was removed
};

inline const char* to_string(AddOutcome o) {
  switch (o) {
    case AddOutcome::kAdded: return "added";
    case AddOutcome::kProjected: return "projected";
    case AddOutcome::kDiscarded: return "discarded";
    case AddOutcome::kReplaced: return "replaced";
  }
  return "?";
}

struct SparseOnlineGPConfig {
  /// α and length-scales. Defaults: the paper's transition model (α = 1, l = 7).
  SquaredExponentialConfig kernel;
  /// σn² > 0, observation noise. The paper leaves it open; 1e-4 matches the reference
  /// exact GP of the issue on pendulum data (targets are nearly noise-free).
  double noise_variance = 1e-4;
  /// Added to K's diagonal in the Cholesky factor only (robust mode), never to the
  /// posterior. 0 is safe because pivots are guarded; > 0 regularises projections.
  double jitter = 0.0;
  /// ν ∈ [0, α): ALD novelty threshold on δ² = k** − kᵀK⁻¹k (eq. 19). The paper gives no
  /// value; 1e-8 keeps ≈ 170 of 2000 raw pendulum inputs at l = 7 (facts.md §5.3).
  double novelty_threshold = 1e-8;
  /// Maximum basis size. Paper: 1000 (transition), 800 (reward).
  Eigen::Index budget = 1000;
  UpdateMode mode = UpdateMode::kRobust;
  NonNovelPolicy non_novel = NonNovelPolicy::kProject;
  BudgetPolicy budget_full = BudgetPolicy::kStop;
  /// Projected update: add the residual δ² to σy² (FITC-like) instead of Csató & Opper's
  /// σy² = qᵀΣq + σn².
  bool projected_residual = false;
  /// Run the drift check every this many add() calls (0: never).
  Eigen::Index drift_check_interval = 500;
  /// Refactorise when the probed relative drift exceeds this.
  double drift_tolerance = 1e-9;

  void validate(Eigen::Index input_dim) const {
    kernel.validate(input_dim);
    PGGPM_ENSURE(std::isfinite(noise_variance) && noise_variance > 0.0 && noise_variance <= 1e12,
                 "SparseOnlineGP: noise_variance must be in (0, 1e12], got %g", noise_variance);
    PGGPM_ENSURE(std::isfinite(jitter) && jitter >= 0.0 && jitter <= 1e-2 * kernel.signal_variance,
                 "SparseOnlineGP: jitter must be in [0, 1e-2·signal_variance], got %g", jitter);
    PGGPM_ENSURE(std::isfinite(novelty_threshold) && novelty_threshold >= 0.0 &&
                     novelty_threshold < kernel.signal_variance,
                 "SparseOnlineGP: novelty_threshold must be in [0, signal_variance = %g), got %g",
                 kernel.signal_variance, novelty_threshold);
    PGGPM_ENSURE(budget >= 1 && budget <= 100000, "SparseOnlineGP: budget must be in [1, 100000], got %lld",
                 static_cast<long long>(budget));
    PGGPM_ENSURE(static_cast<unsigned>(mode) <= 1 && static_cast<unsigned>(non_novel) <= 1 &&
                     static_cast<unsigned>(budget_full) <= 1,
                 "SparseOnlineGP: unknown mode or policy");
    PGGPM_ENSURE(drift_check_interval >= 0, "SparseOnlineGP: drift_check_interval must be >= 0, got %lld",
                 static_cast<long long>(drift_check_interval));
    PGGPM_ENSURE(std::isfinite(drift_tolerance) && drift_tolerance > 0.0,
                 "SparseOnlineGP: drift_tolerance must be > 0, got %g", drift_tolerance);
  }
};

/// Counters since construction (or the last reset()).
struct SparseOnlineGPStats {
  std::uint64_t updates = 0, added = 0, projected = 0, discarded = 0, replaced = 0;
  std::uint64_t drift_checks = 0, refactorizations = 0;
  double last_drift = 0.0;
};

template <int StateDim, int ActionDim, int OutputDim = StateDim, class Scalar_ = double>
class SparseOnlineGP {
 public:
  using Scalar = Scalar_;
  static_assert(std::is_floating_point_v<Scalar>, "SparseOnlineGP needs a floating-point scalar");
  static constexpr int kInputDim =
      (StateDim == Eigen::Dynamic || ActionDim == Eigen::Dynamic) ? Eigen::Dynamic : StateDim + ActionDim;
  using Kernel = SquaredExponentialKernel<kInputDim, Scalar>;
  using Input = Eigen::Matrix<Scalar, kInputDim, 1>;
  using Output = Eigen::Matrix<Scalar, OutputDim, 1>;
  using InputBatch = Eigen::Matrix<Scalar, kInputDim, Eigen::Dynamic>;    // one input per column
  using OutputBatch = Eigen::Matrix<Scalar, OutputDim, Eigen::Dynamic>;  // one output per column
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using BasisMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, kInputDim>;  // one point per row
  using MeanMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, OutputDim>;   // one output per column

  static constexpr char kTag[5] = "SOGP";
  static constexpr std::uint32_t kVersion = 1;

  /// Dimensions that are Eigen::Dynamic in the type must be given here.
  explicit SparseOnlineGP(const SparseOnlineGPConfig& config = {}, Eigen::Index state_dim = StateDim,
                          Eigen::Index action_dim = ActionDim, Eigen::Index output_dim = OutputDim)
      : kernel_(checked(config, state_dim, action_dim, output_dim).kernel, state_dim + action_dim) {
    state_dim_ = state_dim;
    action_dim_ = action_dim;
    output_dim_ = output_dim;
    allocate(config);
  }

  // ---------------------------------------------------------------------------------
  // Learning

  /// Incorporates one sample (x = [s; a], y). O(m²), allocation-free.
  AddOutcome add(const Eigen::Ref<const Input>& x, const Eigen::Ref<const Output>& y) {
    PGGPM_ENSURE(x.size() == input_dim() && y.size() == output_dim(),
                 "SparseOnlineGP::add: input has %lld entries (expected %lld), target %lld (expected %lld)",
                 static_cast<long long>(x.size()), static_cast<long long>(input_dim()),
                 static_cast<long long>(y.size()), static_cast<long long>(output_dim()));
    PGGPM_ENSURE(x.allFinite() && y.allFinite(), "SparseOnlineGP::add: non-finite input or target");
    ++stats_.updates;
    const Eigen::Index m = size_;
    auto k = k_.head(m);
    kernel_.column(basis_.topRows(m), x, k);
    const Scalar kss = kernel_.diagonal();

    // Novelty δ² (eq. 19) and q = K⁻¹k (in v3_). Robust: c = L⁻¹k in v1_.
    auto v1 = v1_.head(m);
    auto q = v3_.head(m);
    Scalar delta2;
    if (m == 0) {
      delta2 = kss;
    } else if (robust()) {
      v1 = k;
      factor(m).template triangularView<Eigen::Lower>().solveInPlace(v1);
      delta2 = kss - v1.squaredNorm();
      q = v1;
      factor(m).transpose().template triangularView<Eigen::Upper>().solveInPlace(q);
    } else {
      q.noalias() = factor(m).template selfadjointView<Eigen::Lower>() * k;
      delta2 = kss - q.dot(k);
    }
    const Scalar pivot = delta2 + (robust() ? jitter_ : Scalar(0));
    const bool novel = delta2 >= static_cast<Scalar>(config_.novelty_threshold) && pivot > pivot_floor(m);

    AddOutcome outcome;
    if (novel && (m < config_.budget || config_.budget_full == BudgetPolicy::kReplace)) {
      grow(x, y, delta2, pivot);
      if (size_ > config_.budget) {
        remove(lowest_score_index());
        outcome = AddOutcome::kReplaced;
        ++stats_.replaced;
      } else {
        outcome = AddOutcome::kAdded;
        ++stats_.added;
      }
    } else if (config_.non_novel == NonNovelPolicy::kProject && m > 0) {
      project(y, std::max(delta2, Scalar(0)));
      outcome = AddOutcome::kProjected;
      ++stats_.projected;
    } else {
      outcome = AddOutcome::kDiscarded;
      ++stats_.discarded;
    }
    if (config_.drift_check_interval > 0 && ++since_check_ >= config_.drift_check_interval) {
      since_check_ = 0;
      if (check_drift() > config_.drift_tolerance) refactorize();
    }
    return outcome;
  }

  /// add() over the columns of xs / ys in order.
  void add_batch(const Eigen::Ref<const InputBatch>& xs, const Eigen::Ref<const OutputBatch>& ys) {
    PGGPM_ENSURE(xs.cols() == ys.cols(), "SparseOnlineGP::add_batch: %lld inputs but %lld targets",
                 static_cast<long long>(xs.cols()), static_cast<long long>(ys.cols()));
    for (Eigen::Index i = 0; i < xs.cols(); ++i) add(xs.col(i), ys.col(i));
  }

  /// Forgets every sample (keeps configuration, prior mean and capacity).
  void reset() {
    size_ = 0;
    alpha_fresh_ = true;
    since_check_ = 0;
    stats_ = {};
    jitter_ = static_cast<Scalar>(config_.jitter);
  }

  /// Constant prior mean f0 per output (0 by default). Only while the model is empty.
  void set_prior_mean(const Eigen::Ref<const Output>& f0) {
    PGGPM_ENSURE(size_ == 0, "SparseOnlineGP::set_prior_mean: the model already holds %lld basis points",
                 static_cast<long long>(size_));
    PGGPM_ENSURE(f0.size() == output_dim() && f0.allFinite(), "SparseOnlineGP::set_prior_mean: bad prior mean");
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

  /// Mean and latent variance for the inputs in the columns of xs.
  void predict(const Eigen::Ref<const InputBatch>& xs, Eigen::Ref<OutputBatch> means,
               Eigen::Ref<Vector> latent_variances) const {
    check_batch(xs, means);
    PGGPM_ENSURE(latent_variances.size() == xs.cols(), "SparseOnlineGP::predict: %lld variances for %lld inputs",
                 static_cast<long long>(latent_variances.size()), static_cast<long long>(xs.cols()));
    for (Eigen::Index i = 0; i < xs.cols(); ++i) latent_variances[i] = predict_unchecked(xs.col(i), means.col(i), true);
  }

  /// Means only: O(m(d + D)) per input after one O(m²D) refresh of α following an update.
  void predict_mean(const Eigen::Ref<const InputBatch>& xs, Eigen::Ref<OutputBatch> means) const {
    check_batch(xs, means);
    for (Eigen::Index i = 0; i < xs.cols(); ++i) predict_unchecked(xs.col(i), means.col(i), false);
  }

  // ---------------------------------------------------------------------------------
  // Numerics

  /// Relative drift of the inverse representation, probed with a fixed vector v:
  /// robust ‖(LLᵀ − K − jI)v‖∞ / (α‖v‖₁), paper ‖QKv − v‖∞ / ‖v‖∞. O(m²·d), no allocation.
  double check_drift() {
    ++stats_.drift_checks;
    const Eigen::Index m = size_;
    if (m == 0) return stats_.last_drift = 0.0;
    auto v = v3_.head(m);
    for (Eigen::Index i = 0; i < m; ++i) v[i] = Scalar(1) + Scalar(i % 7) / Scalar(7);
    auto kv = v2_.head(m);
    multiply_by_k(v, kv);
    auto t = v1_.head(m);
    double drift;
    if (robust()) {
      t.noalias() = factor(m).transpose().template triangularView<Eigen::Upper>() * v;
      auto llt_v = k_.head(m);
      llt_v.noalias() = factor(m).template triangularView<Eigen::Lower>() * t;
      drift = static_cast<double>((llt_v - kv - jitter_ * v).cwiseAbs().maxCoeff() /
                                  (kernel_.diagonal() * v.cwiseAbs().sum()));
    } else {
      t.noalias() = factor(m).template selfadjointView<Eigen::Lower>() * kv;
      drift = static_cast<double>((t - v).cwiseAbs().maxCoeff() / v.cwiseAbs().maxCoeff());
    }
    if (!std::isfinite(drift)) drift = std::numeric_limits<double>::infinity();
    return stats_.last_drift = drift;
  }

  /// Recomputes the inverse representation from the basis points: robust, L from K + jI
  /// (raising the jitter ×10, at most 6 times, if K + jI is numerically not positive
  /// definite); paper, Q = K⁻¹ in place. O(m³), allocation-free. μ and Σ are never
  /// touched. Returns false if even the largest jitter failed (the factor is then not
  /// usable: reset() or load() the model).
  bool refactorize() {
    ++stats_.refactorizations;
    const Eigen::Index m = size_;
    if (m == 0) return true;
    for (int attempt = 0; attempt < 7; ++attempt) {
      fill_gram_lower(m);
      if (robust()) factor(m).diagonal().array() += jitter_;
      if (cholesky_in_place(m)) {
        if (robust()) {
          if (config_.budget_full == BudgetPolicy::kReplace) recompute_inverse_diagonal(m);
        } else {
          invert_cholesky_in_place(m);
        }
        alpha_fresh_ = false;
        return true;
      }
      jitter_ = jitter_ > 0 ? jitter_ * 10 : static_cast<Scalar>(1e-10) * kernel_.diagonal();
    }
    return false;
  }

  // ---------------------------------------------------------------------------------
  // State

  Eigen::Index size() const { return size_; }
  Eigen::Index budget() const { return config_.budget; }
  Eigen::Index input_dim() const { return state_dim_ + action_dim_; }
  Eigen::Index state_dim() const { return state_dim_; }
  Eigen::Index action_dim() const { return action_dim_; }
  Eigen::Index output_dim() const { return output_dim_; }
  bool empty() const { return size_ == 0; }
  const SparseOnlineGPConfig& config() const { return config_; }
  const Kernel& kernel() const { return kernel_; }
  const SparseOnlineGPStats& stats() const { return stats_; }
  Scalar noise_variance() const { return noise_; }
  /// The jitter in use (config().jitter unless a refactorisation had to raise it).
  Scalar jitter() const { return jitter_; }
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

  /// K⁻¹ as this model holds it (robust: (LLᵀ)⁻¹ = (K + jI)⁻¹; paper: Q).
  Matrix inverse_gram() const {
    const Eigen::Index m = size_;
    if (!robust()) return factor(m).template selfadjointView<Eigen::Lower>();
    Matrix inv = Matrix::Identity(m, m);
    factor(m).template triangularView<Eigen::Lower>().solveInPlace(inv);
    factor(m).transpose().template triangularView<Eigen::Upper>().solveInPlace(inv);
    return inv;
  }

  // ---------------------------------------------------------------------------------
  // Save / load (pggpm binary record "SOGP" v1; round-trips bit for bit)

  std::string save() const {
    io::BinaryWriter w(kTag, kVersion);
    w.pod(static_cast<std::int64_t>(state_dim_));
    w.pod(static_cast<std::int64_t>(action_dim_));
    w.pod(static_cast<std::int64_t>(output_dim_));
    w.pod(static_cast<std::uint8_t>(sizeof(Scalar)));
    w.pod(config_.kernel.signal_variance);
    w.matrix(config_.kernel.length_scales);
    w.pod(config_.noise_variance);
    w.pod(config_.jitter);
    w.pod(config_.novelty_threshold);
    w.pod(static_cast<std::int64_t>(config_.budget));
    w.pod(static_cast<std::uint8_t>(config_.mode));
    w.pod(static_cast<std::uint8_t>(config_.non_novel));
    w.pod(static_cast<std::uint8_t>(config_.budget_full));
    w.boolean(config_.projected_residual);
    w.pod(static_cast<std::int64_t>(config_.drift_check_interval));
    w.pod(config_.drift_tolerance);
    const Eigen::Index m = size_;
    w.pod(static_cast<std::int64_t>(m));
    w.pod(static_cast<std::int64_t>(since_check_));
    w.pod(jitter_);
    w.pod(stats_.updates);
    w.pod(stats_.added);
    w.pod(stats_.projected);
    w.pod(stats_.discarded);
    w.pod(stats_.replaced);
    w.pod(stats_.drift_checks);
    w.pod(stats_.refactorizations);
    w.pod(stats_.last_drift);
    w.matrix(prior_mean_);
    w.matrix(basis_.topRows(m));
    w.matrix(mean_.topRows(m));
    for (Eigen::Index j = 0; j < m; ++j) w.matrix(cov_.col(j).segment(j, m - j));
    for (Eigen::Index j = 0; j < m; ++j) w.matrix(kfac_.col(j).segment(j, m - j));
    w.matrix(diag_q_.head(m));
    return w.finish();
  }

  /// Restores a record written by save(). The record's dimensions and scalar type must
  /// match this object's; its configuration replaces this one's (reallocating if the
  /// budget differs). Truncated, corrupt or mismatched records are refused.
  void load(std::string_view record) {
    io::BinaryReader r(record, kTag, kVersion, "GP model");
    const auto sd = r.pod<std::int64_t>(), ad = r.pod<std::int64_t>(), od = r.pod<std::int64_t>();
    PGGPM_ENSURE(sd == state_dim_ && ad == action_dim_ && od == output_dim_,
                 "GP model: stored dimensions (state %lld, action %lld, output %lld) do not match this model's "
                 "(%lld, %lld, %lld)",
                 static_cast<long long>(sd), static_cast<long long>(ad), static_cast<long long>(od),
                 static_cast<long long>(state_dim_), static_cast<long long>(action_dim_),
                 static_cast<long long>(output_dim_));
    const auto width = r.pod<std::uint8_t>();
    PGGPM_ENSURE(width == sizeof(Scalar), "GP model: stored scalar is %u bytes wide, this model's is %zu",
                 static_cast<unsigned>(width), sizeof(Scalar));
    SparseOnlineGPConfig c;
    c.kernel.signal_variance = r.pod<double>();
    r.matrix(c.kernel.length_scales);
    PGGPM_ENSURE(c.kernel.length_scales.cols() == 1, "GP model: corrupt length-scales");
    c.noise_variance = r.pod<double>();
    c.jitter = r.pod<double>();
    c.novelty_threshold = r.pod<double>();
    c.budget = static_cast<Eigen::Index>(r.pod<std::int64_t>());
    c.mode = static_cast<UpdateMode>(r.pod<std::uint8_t>());
    c.non_novel = static_cast<NonNovelPolicy>(r.pod<std::uint8_t>());
    c.budget_full = static_cast<BudgetPolicy>(r.pod<std::uint8_t>());
    c.projected_residual = r.boolean();
    c.drift_check_interval = static_cast<Eigen::Index>(r.pod<std::int64_t>());
    c.drift_tolerance = r.pod<double>();
    c.validate(input_dim());
    const auto m = r.pod<std::int64_t>();
    PGGPM_ENSURE(m >= 0 && m <= c.budget, "GP model: stored basis size %lld outside [0, budget %lld]",
                 static_cast<long long>(m), static_cast<long long>(c.budget));
    const auto since = r.pod<std::int64_t>();
    const auto jitter = r.pod<Scalar>();
    SparseOnlineGPStats s;
    s.updates = r.pod<std::uint64_t>();
    s.added = r.pod<std::uint64_t>();
    s.projected = r.pod<std::uint64_t>();
    s.discarded = r.pod<std::uint64_t>();
    s.replaced = r.pod<std::uint64_t>();
    s.drift_checks = r.pod<std::uint64_t>();
    s.refactorizations = r.pod<std::uint64_t>();
    s.last_drift = r.pod<double>();
    // Everything is validated into temporaries first, so a refused record leaves *this intact.
    SparseOnlineGP tmp(c, state_dim_, action_dim_, output_dim_);
    r.matrix(tmp.prior_mean_, od, 1);
    auto basis = tmp.basis_.topRows(m);
    r.matrix_into(basis);
    auto mean = tmp.mean_.topRows(m);
    r.matrix_into(mean);
    for (Eigen::Index j = 0; j < m; ++j) {
      auto seg = tmp.cov_.col(j).segment(j, m - j);
      r.matrix_into(seg);
    }
    for (Eigen::Index j = 0; j < m; ++j) {
      auto seg = tmp.kfac_.col(j).segment(j, m - j);
      r.matrix_into(seg);
    }
    auto dq = tmp.diag_q_.head(m);
    r.matrix_into(dq);
    r.expect_end();
    tmp.size_ = m;
    tmp.since_check_ = since;
    tmp.jitter_ = jitter;
    tmp.stats_ = s;
    tmp.alpha_fresh_ = m == 0;
    *this = std::move(tmp);
  }

  void save_file(const std::string& path) const { io::write_file_atomic(path, save()); }
  void load_file(const std::string& path) { load(io::read_file(path)); }

 private:
  static const SparseOnlineGPConfig& checked(const SparseOnlineGPConfig& config, Eigen::Index sd, Eigen::Index ad,
                                             Eigen::Index od) {
    PGGPM_ENSURE(sd >= 1 && (StateDim == Eigen::Dynamic || sd == StateDim) && ad >= 0 &&
                     (ActionDim == Eigen::Dynamic || ad == ActionDim) && od >= 1 &&
                     (OutputDim == Eigen::Dynamic || od == OutputDim),
                 "SparseOnlineGP: dimensions (state %lld, action %lld, output %lld) do not fit the type (%d, %d, %d)",
                 static_cast<long long>(sd), static_cast<long long>(ad), static_cast<long long>(od), StateDim,
                 ActionDim, OutputDim);
    config.validate(sd + ad);
    return config;
  }

  void allocate(const SparseOnlineGPConfig& config) {
    config_ = config;
    const Eigen::Index cap = config.budget + 1;  // one transient slot for kReplace
    const Eigen::Index d = input_dim();
    basis_.setZero(cap, d);
    mean_.setZero(cap, output_dim_);
    alpha_.setZero(cap, output_dim_);
    // Σ and the factor are read only in the lower triangle of their leading m × m block,
    // which grow() writes row by row: leaving the capacity unwritten keeps construction
    // from touching (page-faulting) (budget + 1)² entries twice that a model may never use.
    cov_.resize(cap, cap);
    kfac_.resize(cap, cap);
    diag_q_.setZero(cap);
    k_.setZero(cap);
    v1_.setZero(cap);
    v2_.setZero(cap);
    v3_.setZero(cap);
    pk_.setZero(cap);
    pv_.setZero(cap);
    prior_mean_.setZero(output_dim_);
    xtmp_.setZero(d);
    yhat_.setZero(output_dim_);
    err_.setZero(output_dim_);
    noise_ = static_cast<Scalar>(config.noise_variance);
    jitter_ = static_cast<Scalar>(config.jitter);
  }

  bool robust() const { return config_.mode == UpdateMode::kRobust; }
  auto factor(Eigen::Index m) { return kfac_.topLeftCorner(m, m); }
  auto factor(Eigen::Index m) const { return kfac_.topLeftCorner(m, m); }
  auto cov(Eigen::Index m) { return cov_.topLeftCorner(m, m); }
  auto cov(Eigen::Index m) const { return cov_.topLeftCorner(m, m); }

  Scalar pivot_floor(Eigen::Index m) const {
    return Scalar(8) * Scalar(m + 1) * std::numeric_limits<Scalar>::epsilon() * (kernel_.diagonal() + jitter_);
  }

  // Grows the basis by x (SPEC §1.3): k_ holds k, v3_ q = K⁻¹k, v1_ c = L⁻¹k (robust).
  void grow(const Eigen::Ref<const Input>& x, const Eigen::Ref<const Output>& y, Scalar delta2, Scalar pivot) {
    const Eigen::Index m = size_;
    auto q = v3_.head(m);
    auto h = v2_.head(m);
    // ŷ − f0 = qᵀ(μ − f0), h = Σq, c = δ² + qᵀh, σy² = c + σn².
    yhat_.noalias() = mean_.topRows(m).transpose() * q;
    h.noalias() = cov(m).template selfadjointView<Eigen::Lower>() * q;
    const Scalar c = std::max(delta2, Scalar(0)) + std::max(q.dot(h), Scalar(0));
    const Scalar sy2 = c + noise_;
    err_ = (y - prior_mean_ - yhat_) / sy2;
    // μ ← [μ; ŷ] + [h; c] eᵀ/σy²  (17b);  Σ ← [[Σ, h], [hᵀ, c]] − [h; c][h; c]ᵀ/σy²  (17c).
    mean_.topRows(m).noalias() += h * err_.transpose();
    mean_.row(m) = (yhat_ + c * err_).transpose();
    cov(m).template selfadjointView<Eigen::Lower>().rankUpdate(h, -Scalar(1) / sy2);
    cov_.row(m).head(m) = h.transpose() * (noise_ / sy2);
    cov_(m, m) = c * noise_ / sy2;
    if (robust()) {
      kfac_.row(m).head(m) = v1_.head(m).transpose();
      kfac_(m, m) = std::sqrt(pivot);
      if (config_.budget_full == BudgetPolicy::kReplace) {
        // diag((K + jI)⁻¹) of the bordered inverse: += q²/pivot, new entry 1/pivot.
        diag_q_.head(m).array() += q.array().square() / pivot;
        diag_q_[m] = Scalar(1) / pivot;
      }
    } else {
      // Q ← [[Q, 0], [0, 0]] + [q; −1][q; −1]ᵀ/δ²  (18).
      factor(m).template selfadjointView<Eigen::Lower>().rankUpdate(q, Scalar(1) / delta2);
      kfac_.row(m).head(m) = -q.transpose() / delta2;
      kfac_(m, m) = Scalar(1) / delta2;
    }
    basis_.row(m) = x.transpose();
    ++size_;
    alpha_fresh_ = false;
  }

  // Projected update (Csató & Opper): f(x) ≈ qᵀf_X with q = K⁻¹k in v3_.
  void project(const Eigen::Ref<const Output>& y, Scalar delta2) {
    const Eigen::Index m = size_;
    auto q = v3_.head(m);
    auto h = v2_.head(m);
    yhat_.noalias() = mean_.topRows(m).transpose() * q;
    h.noalias() = cov(m).template selfadjointView<Eigen::Lower>() * q;
    const Scalar residual = config_.projected_residual ? delta2 : Scalar(0);
    const Scalar sy2 = std::max(q.dot(h), Scalar(0)) + residual + noise_;
    err_ = (y - prior_mean_ - yhat_) / sy2;
    mean_.topRows(m).noalias() += h * err_.transpose();
    cov(m).template selfadjointView<Eigen::Lower>().rankUpdate(h, -Scalar(1) / sy2);
    alpha_fresh_ = false;
  }

  // Smallest ‖α_i‖² / (K⁻¹)_ii (the RKHS norm of the mean change removing i makes).
  Eigen::Index lowest_score_index() const {
    refresh_alpha();
    Eigen::Index best = 0;
    Scalar best_score = std::numeric_limits<Scalar>::infinity();
    for (Eigen::Index i = 0; i < size_; ++i) {
      const Scalar qii = robust() ? diag_q_[i] : kfac_(i, i);
      const Scalar score = alpha_.row(i).squaredNorm() / qii;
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
    for (Eigen::Index d = 0; d < output_dim_; ++d) {
      auto a = alpha_.col(d).head(m);
      if (robust()) {
        a = mean_.col(d).head(m);
        factor(m).template triangularView<Eigen::Lower>().solveInPlace(a);
        factor(m).transpose().template triangularView<Eigen::Upper>().solveInPlace(a);
      } else {
        a.noalias() = factor(m).template selfadjointView<Eigen::Lower>() * mean_.col(d).head(m);
      }
    }
    alpha_fresh_ = true;
  }

  // Removes basis point j by marginalising it out of the posterior (SPEC §1.5).
  void remove(Eigen::Index j) {
    const Eigen::Index m = size_;
    PGGPM_ASSERT(j >= 0 && j < m);
    if (robust()) {
      // z = L⁻¹e_j (zero above j), Q_jj = ‖z‖², Qe_j = L⁻ᵀz; diag(Q) ← diag(Q) − (Qe_j)²/Q_jj.
      auto u = v3_.head(m);
      u.setZero();
      u[j] = Scalar(1);
      auto tail = u.tail(m - j);
      kfac_.block(j, j, m - j, m - j).template triangularView<Eigen::Lower>().solveInPlace(tail);
      const Scalar qjj = tail.squaredNorm();
      factor(m).transpose().template triangularView<Eigen::Upper>().solveInPlace(u);
      diag_q_.head(m).array() -= u.array().square() / qjj;
      // L without row/column j: the trailing block absorbs l32 by a rank-one update.
      if (j + 1 < m) {
        auto w = v1_.head(m - j - 1);
        w = kfac_.col(j).tail(m - j - 1);
        cholesky_rank_one_update(kfac_.block(j + 1, j + 1, m - j - 1, m - j - 1), w);
      }
      drop_index(diag_q_, m, j);
    } else {
      // Q ← Q − Q_:,j Q_j,: / Q_jj (its Schur complement).
      auto qj = v2_.head(m);
      symmetric_column(kfac_, m, j, qj);
      factor(m).template selfadjointView<Eigen::Lower>().rankUpdate(qj, -Scalar(1) / kfac_(j, j));
    }
    drop_index_lower(kfac_, m, j);
    drop_index_lower(cov_, m, j);
    for (Eigen::Index d = 0; d < mean_.cols(); ++d) drop_index(mean_.col(d), m, j);
    for (Eigen::Index d = 0; d < basis_.cols(); ++d) drop_index(basis_.col(d), m, j);
    --size_;
    alpha_fresh_ = false;
  }

  Scalar predict_unchecked(const Eigen::Ref<const Input>& x, Eigen::Ref<Output> mean, bool variance) const {
    const Eigen::Index m = size_;
    const Scalar kss = kernel_.diagonal();
    if (m == 0) {
      mean = prior_mean_;
      return kss;
    }
    refresh_alpha();
    auto k = pk_.head(m);
    kernel_.column(basis_.topRows(m), x, k);
    mean.noalias() = alpha_.topRows(m).transpose() * k;
    mean += prior_mean_;
    if (!variance) return 0;
    // k** − kᵀK⁻¹k + qᵀΣq with q = K⁻¹k.
    auto q = pv_.head(m);
    Scalar explained;
    if (robust()) {
      q = k;
      factor(m).template triangularView<Eigen::Lower>().solveInPlace(q);
      explained = q.squaredNorm();
      factor(m).transpose().template triangularView<Eigen::Upper>().solveInPlace(q);
    } else {
      q.noalias() = factor(m).template selfadjointView<Eigen::Lower>() * k;
      explained = q.dot(k);
    }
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

  // Lower triangle of the factor buffer ← K (from the basis points).
  void fill_gram_lower(Eigen::Index m) {
    for (Eigen::Index j = 0; j < m; ++j) {
      auto col = pk_.head(m);
      xtmp_ = basis_.row(j).transpose();
      kernel_.column(basis_.topRows(m), xtmp_, col);
      kfac_.col(j).segment(j, m - j) = col.tail(m - j);
    }
  }

  // Left-looking Cholesky of the leading m × m lower triangle, in place, with the same
  // pivot guard as the appends. Unblocked on purpose: Eigen's blocked LLT allocates
  // panel workspace for large m, and this runs inside add().
  bool cholesky_in_place(Eigen::Index m) {
    auto A = factor(m);
    for (Eigen::Index j = 0; j < m; ++j) {
      if (j > 0) A.col(j).tail(m - j).noalias() -= A.block(j, 0, m - j, j) * A.row(j).head(j).transpose();
      const Scalar d = A(j, j);
      if (!(d > pivot_floor(j))) return false;
      A(j, j) = std::sqrt(d);
      A.col(j).tail(m - j - 1) /= A(j, j);
    }
    return true;
  }


  // diag((LLᵀ)⁻¹)_i = ‖L⁻¹e_i‖², by one triangular solve per i (O(m³/3), no storage).
  void recompute_inverse_diagonal(Eigen::Index m) {
    for (Eigen::Index i = 0; i < m; ++i) {
      auto z = v1_.head(m - i);
      z.setZero();
      z[0] = Scalar(1);
      kfac_.block(i, i, m - i, m - i).template triangularView<Eigen::Lower>().solveInPlace(z);
      diag_q_[i] = z.squaredNorm();
    }
  }

  // Lower triangle holds L (LLᵀ = K); replace it by the lower triangle of K⁻¹ = L⁻ᵀL⁻¹.
  void invert_cholesky_in_place(Eigen::Index m) {
    auto A = factor(m);
    // M = L⁻¹ in place, columns from the last (each uses the already inverted trailing block).
    for (Eigen::Index j = m - 1; j >= 0; --j) {
      A(j, j) = Scalar(1) / A(j, j);
      const Eigen::Index n = m - j - 1;
      if (n == 0) continue;
      auto t = v1_.head(n);
      t.noalias() = A.block(j + 1, j + 1, n, n).template triangularView<Eigen::Lower>() * A.col(j).tail(n);
      A.col(j).tail(n) = -A(j, j) * t;
    }
    // K⁻¹ = MᵀM: (i, j≤i) = M(i:, i)·M(i:, j); row i is written after every read of it.
    for (Eigen::Index i = 0; i < m; ++i) {
      for (Eigen::Index j = 0; j < i; ++j) A(i, j) = A.col(i).tail(m - i).dot(A.col(j).tail(m - i));
      A(i, i) = A.col(i).tail(m - i).squaredNorm();
    }
  }

  // out = column j of the symmetric matrix whose lower triangle M holds.
  template <class Out>
  static void symmetric_column(const Matrix& M, Eigen::Index m, Eigen::Index j, Out& out) {
    out.head(j) = M.row(j).head(j).transpose();
    out.tail(m - j) = M.col(j).segment(j, m - j);
  }

  // L̃L̃ᵀ = LLᵀ + wwᵀ for lower-triangular L, in place (w is overwritten). O(n²).
  template <class Block, class W>
  static void cholesky_rank_one_update(Block L, W& w) {
    const Eigen::Index n = L.rows();
    for (Eigen::Index i = 0; i < n; ++i) {
      const Scalar lii = L(i, i);
      const Scalar r = std::hypot(lii, w[i]);
      const Scalar c = r / lii, s = w[i] / lii;
      L(i, i) = r;
      const Eigen::Index rest = n - i - 1;
      if (rest == 0) break;
      L.col(i).tail(rest) = (L.col(i).tail(rest) + s * w.tail(rest)) / c;
      w.tail(rest) = c * w.tail(rest) - s * L.col(i).tail(rest);
    }
  }

  // Removes index j from the leading m × m lower triangle stored in M.
  static void drop_index_lower(Matrix& M, Eigen::Index m, Eigen::Index j) {
    const Eigen::Index after = m - 1 - j;
    for (Eigen::Index col = 0; col < j; ++col)
      if (after > 0) std::memmove(&M(j, col), &M(j + 1, col), static_cast<std::size_t>(after) * sizeof(Scalar));
    for (Eigen::Index col = j; col + 1 < m; ++col)
      std::memmove(&M(col, col), &M(col + 1, col + 1), static_cast<std::size_t>(m - 1 - col) * sizeof(Scalar));
  }

  // Removes entry j from the first m entries of a contiguous column.
  template <class Col>
  static void drop_index(Col&& v, Eigen::Index m, Eigen::Index j) {
    if (j + 1 < m) std::memmove(&v[j], &v[j + 1], static_cast<std::size_t>(m - 1 - j) * sizeof(Scalar));
  }

  SparseOnlineGPConfig config_;
  Kernel kernel_;
  Eigen::Index state_dim_ = 0, action_dim_ = 0, output_dim_ = 0;
  Eigen::Index size_ = 0;
  Eigen::Index since_check_ = 0;
  Scalar noise_ = 0, jitter_ = 0;
  SparseOnlineGPStats stats_;
  Output prior_mean_;
  BasisMatrix basis_;  // cap × d
  MeanMatrix mean_;    // μ − f0                                   (cap × D)
  Matrix cov_;         // Σ (lower triangle, cap × cap)
  Matrix kfac_;        // robust: L, LLᵀ = K + jI; paper: Q = K⁻¹ (lower triangle)
  Vector diag_q_;      // robust + kReplace: diag((K + jI)⁻¹)
  Vector k_, v1_, v2_, v3_;                 // add() scratch
  mutable Vector pk_, pv_;                  // predict() scratch
  mutable Input xtmp_;                      // a basis row as a contiguous input
  mutable Output yhat_, err_;
  mutable MeanMatrix alpha_;                // K⁻¹(μ − f0), valid while alpha_fresh_
  mutable bool alpha_fresh_ = true;
};

}  // namespace pggpm::gp
