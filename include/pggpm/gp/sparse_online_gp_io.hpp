// SPDX-License-Identifier: MIT
#pragma once
// Records of a SparseOnlineGP (pggpm binary record "SOGP" v1, io/binary.hpp): save /
// load in memory and to files. Round-trips bit for bit. load() checks everything before
// it allocates or changes the model: dimensions and scalar width, every configuration
// field (the budget against the memory it would need), sizes against the budget, and
// every stored number against the bound the model keeps when it is built and updated:
// the drift-check counter below its interval, |μ − f0| ≤ √(largest Scalar) (what add()
// accepts as a target and keeps the mean within), |Σ_ij| within 2σn², the Cholesky
// factor's entries within 2√(α + jitter) and its pivots above half their floor, K⁻¹
// (paper mode) and diag(K⁻¹) within max^(1/4), the jitter within what refactorisations
// can raise it to. So a
// record that loads predicts finite values and saves a record that loads again
// (tests/gp/test_record_bounds.cpp, fuzz/fuzz_gp_load.cpp). A refused record leaves
// the model as it was.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "pggpm/core/assert.hpp"
#include "pggpm/gp/sparse_online_gp.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/io/file.hpp"

namespace pggpm::gp {

namespace detail {

template <class GP>
struct SparseOnlineGPRecord {
  using Scalar = typename GP::Scalar;
  static constexpr char kTag[5] = "SOGP";
  static constexpr std::uint32_t kVersion = 1;

  static std::string save(const GP& gp) {
    io::BinaryWriter w(kTag, kVersion);
    const auto& config = gp.settings_;
    w.pod(static_cast<std::int64_t>(gp.state_dim_));
    w.pod(static_cast<std::int64_t>(gp.action_dim_));
    w.pod(static_cast<std::int64_t>(gp.output_dim_));
    w.pod(static_cast<std::uint8_t>(sizeof(Scalar)));
    w.pod(gp.kernel_.signal_variance_parameter());
    w.matrix(gp.kernel_.length_scales());
    w.pod(config.noise_variance);
    w.pod(config.jitter);
    w.pod(config.novelty_threshold);
    w.pod(static_cast<std::int64_t>(config.budget));
    w.pod(static_cast<std::uint8_t>(config.mode));
    w.pod(static_cast<std::uint8_t>(config.non_novel));
    w.pod(static_cast<std::uint8_t>(config.budget_full));
    w.boolean(config.projected_residual);
    w.pod(static_cast<std::int64_t>(config.drift_check_interval));
    w.pod(config.drift_tolerance);
    const Eigen::Index m = gp.size_;
    w.pod(static_cast<std::int64_t>(m));
    w.pod(static_cast<std::int64_t>(gp.since_check_));
    w.pod(gp.inverse_.jitter());
    const auto& s = gp.stats_;
    w.pod(s.updates);
    w.pod(s.added);
    w.pod(s.projected);
    w.pod(s.discarded);
    w.pod(s.replaced);
    w.pod(s.drift_checks);
    w.pod(s.refactorizations);
    w.pod(s.last_drift);
    w.matrix(gp.prior_mean_);
    w.matrix(gp.basis_.topRows(m));
    w.matrix(gp.mean_.topRows(m));
    for (Eigen::Index j = 0; j < m; ++j) w.matrix(gp.cov_.col(j).segment(j, m - j));
    const auto& lower = gp.inverse_.lower();
    for (Eigen::Index j = 0; j < m; ++j) w.matrix(lower.col(j).segment(j, m - j));
    w.matrix(gp.inverse_.stored_inverse_diagonal().head(m));
    return w.finish();
  }

  static void load(GP& gp, std::string_view record) {
    io::BinaryReader r(record, kTag, kVersion, "GP model");
    const auto sd = r.pod<std::int64_t>(), ad = r.pod<std::int64_t>(), od = r.pod<std::int64_t>();
    PGGPM_ENSURE(sd == gp.state_dim_ && ad == gp.action_dim_ && od == gp.output_dim_,
                 "GP model: stored dimensions (state %lld, action %lld, output %lld) do not match this model's "
                 "(%lld, %lld, %lld)",
                 static_cast<long long>(sd), static_cast<long long>(ad), static_cast<long long>(od),
                 static_cast<long long>(gp.state_dim_), static_cast<long long>(gp.action_dim_),
                 static_cast<long long>(gp.output_dim_));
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
    // Bounds every field, the budget by the memory it needs, before anything is allocated.
    c.validate(gp.input_dim(), gp.output_dim_, sizeof(Scalar));
    const auto m = r.pod<std::int64_t>();
    PGGPM_ENSURE(m >= 0 && m <= c.budget, "GP model: stored basis size %lld outside [0, budget %lld]",
                 static_cast<long long>(m), static_cast<long long>(c.budget));
    // add() counts up to the interval and then restarts at 0; the counter never reaches it.
    const auto since = r.pod<std::int64_t>();
    const std::int64_t since_end = std::max<std::int64_t>(c.drift_check_interval, 1);
    PGGPM_ENSURE(since >= 0 && since < since_end, "GP model: drift-check counter %lld outside [0, %lld)",
                 static_cast<long long>(since), static_cast<long long>(since_end));
    // A refactorisation raises the jitter x10 only while K + jI fails to factorise, which
    // it cannot once jI exceeds the Gram matrix's off-diagonal row sums (m·α).
    const auto jitter = r.pod<Scalar>();
    const double max_jitter = std::max(c.jitter, 10.0 * static_cast<double>(c.budget + 1) * c.kernel.signal_variance);
    PGGPM_ENSURE(std::isfinite(jitter) && jitter >= 0 && static_cast<double>(jitter) <= max_jitter,
                 "GP model: jitter in use %g is outside [0, %g]", static_cast<double>(jitter), max_jitter);
    SparseOnlineGPStats s;
    s.updates = r.pod<std::uint64_t>();
    s.added = r.pod<std::uint64_t>();
    s.projected = r.pod<std::uint64_t>();
    s.discarded = r.pod<std::uint64_t>();
    s.replaced = r.pod<std::uint64_t>();
    s.drift_checks = r.pod<std::uint64_t>();
    s.refactorizations = r.pod<std::uint64_t>();
    s.last_drift = r.pod<double>();
    // A drift that was not finite is recorded as +inf; NaN or a negative drift is corrupt.
    PGGPM_ENSURE(s.last_drift >= 0, "GP model: corrupt last drift %g", s.last_drift);
    // Everything is read into a fresh model first, so a refused record leaves gp intact.
    GP tmp(c, gp.state_dim_, gp.action_dim_, gp.output_dim_);
    r.matrix(tmp.prior_mean_, od, 1);
    expect_finite(tmp.prior_mean_, "prior mean");
    PGGPM_ENSURE(tmp.prior_mean_.cwiseAbs().maxCoeff() <= GP::max_target_magnitude(),
                 "GP model: prior mean beyond the largest magnitude the model holds (%g)",
                 static_cast<double>(GP::max_target_magnitude()));
    auto basis = tmp.basis_.topRows(m);
    r.matrix_into(basis);
    expect_finite(basis, "basis points");
    // Each stored value within the bound the updates keep (the header's "Bounds" note).
    const Scalar big = GP::max_target_magnitude(), huge = max_factor_magnitude();
    auto mean = tmp.mean_.topRows(m);
    r.matrix_into(mean);
    expect_within(mean, big, "posterior mean");
    // A basis point enters Σ with variance cσn²/(c + σn²) < σn², and the later updates
    // only shrink Σ (positive semi-definite), so |Σ_ij| ≤ σn²; the factor 2 is rounding room.
    const Scalar alpha = tmp.kernel_.diagonal();
    for (Eigen::Index j = 0; j < m; ++j) {
      auto seg = tmp.cov_.col(j).segment(j, m - j);
      r.matrix_into(seg);
      expect_within(seg, 2 * tmp.noise_, "posterior covariance");
    }
    // kCholesky: the rows of L have norm √(α + jitter), and every pivot passed the floor
    // it was added with; kRecursiveInverse: Q = K⁻¹ has a positive diagonal.
    auto& lower = tmp.inverse_.lower();
    const bool cholesky = c.mode == UpdateMode::kCholesky;
    const Scalar row_bound = 2 * std::sqrt(alpha + jitter);
    for (Eigen::Index j = 0; j < m; ++j) {
      auto seg = lower.col(j).segment(j, m - j);
      r.matrix_into(seg);
      expect_within(seg, cholesky ? row_bound : huge, cholesky ? "Cholesky factor" : "inverse Gram matrix");
      const Scalar floor = detail::pivot_floor(j, alpha + jitter);
      PGGPM_ENSURE(!cholesky || (seg[0] > 0 && seg[0] * seg[0] >= floor / 2),
                   "GP model: Cholesky factor has a pivot %g at %lld, below its floor %g", static_cast<double>(seg[0]),
                   static_cast<long long>(j), static_cast<double>(std::sqrt(floor)));
    }
    auto dq = tmp.inverse_.stored_inverse_diagonal().head(m);
    r.matrix_into(dq);
    expect_within(dq, huge, "inverse diagonal");
    r.expect_end();
    tmp.size_ = m;
    tmp.since_check_ = since;
    tmp.inverse_.set_jitter(jitter);
    tmp.stats_ = s;
    tmp.alpha_fresh_ = m == 0;
    gp = std::move(tmp);
  }

  // Bound of Q = K⁻¹, the inverse diagonal: max^(1/4), so that products of two such
  // values with bounded data stay finite.
  static Scalar max_factor_magnitude() { return std::sqrt(GP::max_target_magnitude()); }

  template <class Derived>
  static void expect_within(const Eigen::MatrixBase<Derived>& values, Scalar bound, const char* what) {
    expect_finite(values, what);
    PGGPM_ENSURE(values.size() == 0 || values.cwiseAbs().maxCoeff() <= bound,
                 "GP model: the stored %s holds %g, beyond the largest magnitude the model keeps (%g)", what,
                 static_cast<double>(values.cwiseAbs().maxCoeff()), static_cast<double>(bound));
  }

  template <class Derived>
  static void expect_finite(const Eigen::DenseBase<Derived>& values, const char* what) {
    PGGPM_ENSURE(values.allFinite(), "GP model: the stored %s holds a non-finite value", what);
  }
};

}  // namespace detail

/// The model as a "SOGP" record.
template <int S, int A, int D, class Scalar, int MaxBudget>
std::string save(const SparseOnlineGP<S, A, D, Scalar, MaxBudget>& gp) {
  return detail::SparseOnlineGPRecord<SparseOnlineGP<S, A, D, Scalar, MaxBudget>>::save(gp);
}

/// Restores a record written by save(). The record's dimensions and scalar type must
/// match the model's; its configuration replaces the model's (reallocating if the budget
/// differs). Truncated, corrupt, poisoned (non-finite) or mismatched records are refused
/// and leave the model unchanged.
template <int S, int A, int D, class Scalar, int MaxBudget>
void load(SparseOnlineGP<S, A, D, Scalar, MaxBudget>& gp, std::string_view record) {
  detail::SparseOnlineGPRecord<SparseOnlineGP<S, A, D, Scalar, MaxBudget>>::load(gp, record);
}

/// save() to a file, atomically (io/file.hpp).
template <int S, int A, int D, class Scalar, int MaxBudget>
void save_file(const SparseOnlineGP<S, A, D, Scalar, MaxBudget>& gp, const std::string& path) {
  io::write_file_atomic(path, save(gp));
}

/// load() from a file.
template <int S, int A, int D, class Scalar, int MaxBudget>
void load_file(SparseOnlineGP<S, A, D, Scalar, MaxBudget>& gp, const std::string& path) {
  load(gp, io::read_file(path));
}

}  // namespace pggpm::gp
