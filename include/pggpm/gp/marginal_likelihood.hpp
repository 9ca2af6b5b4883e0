// SPDX-License-Identifier: MIT
#pragma once
// The log marginal likelihood of an exact GP with the squared-exponential kernel
// (gp/kernel.hpp) and Gaussian noise, and its gradient in log hyper-parameters
// (docs/spec.md §4.9). D outputs share one kernel and are independent given it, so their
// log likelihoods add:
//
//   log p(Y | X, θ) = Σ_o [ −½ y_oᵀ K⁻¹ y_o − ½ log|K| − n/2 log 2π ],  K = K_f + σn² I,
//
// θ = (log α, log l_1 … log l_L, log σn²), L = 1 (isotropic) or the input dimension (ARD).
// The prior mean is 0: the data are given in the GP's own units (gp/scaling.hpp's scaled
// inputs and targets, whose target offset is the sparse GP's prior mean).
//
// Cost: one Cholesky factor and one inverse of the n × n matrix K per evaluation, O(n³);
// n is a subset of the data (a few hundred to a few thousand points). Not a hot path:
// evaluate() allocates on its first call and reuses its buffers after that. A K that is not
// positive definite in floating point is reported (evaluate() returns false), not thrown.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "pggpm/core/assert.hpp"
#include "pggpm/gp/kernel.hpp"

namespace pggpm::gp {

/// A kernel and an observation noise: what the marginal likelihood is a function of.
struct GPHyperparameters {
  SquaredExponentialConfig kernel;
  double noise_variance = 1e-4;

  /// θ = (log α, log l_1 … log l_L, log σn²).
  Eigen::VectorXd to_log() const {
    const Eigen::Index L = kernel.length_scales.size();
    Eigen::VectorXd theta(L + 2);
    theta[0] = std::log(kernel.signal_variance);
    theta.segment(1, L) = kernel.length_scales.array().log().matrix();
    theta[L + 1] = std::log(noise_variance);
    return theta;
  }
  /// The inverse of to_log(): θ holds 1 + L + 1 entries.
  static GPHyperparameters from_log(const Eigen::Ref<const Eigen::VectorXd>& theta) {
    PGGPM_ENSURE(theta.size() >= 3,
                 "GPHyperparameters: %lld log-parameters (expected log α, the length-scales, "
                 "log σn²)",
                 static_cast<long long>(theta.size()));
    GPHyperparameters h;
    h.kernel.signal_variance = std::exp(theta[0]);
    h.kernel.length_scales = theta.segment(1, theta.size() - 2).array().exp().matrix();
    h.noise_variance = std::exp(theta[theta.size() - 1]);
    return h;
  }
};

class MarginalLikelihood {
 public:
  /// `inputs` is d × n (one point per column), `targets` D × n (one output per row).
  /// Refuses n = 0, mismatched sizes and non-finite data.
  MarginalLikelihood(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::MatrixXd>& targets)
      : points_(inputs.transpose()), targets_(targets.transpose()) {
    PGGPM_ENSURE(inputs.cols() >= 1, "MarginalLikelihood: no data points (n = 0)");
    PGGPM_ENSURE(inputs.rows() >= 1 && targets.rows() >= 1,
                 "MarginalLikelihood: inputs have %lld rows and targets %lld (each needs at least one)",
                 static_cast<long long>(inputs.rows()), static_cast<long long>(targets.rows()));
    PGGPM_ENSURE(targets.cols() == inputs.cols(), "MarginalLikelihood: %lld input points but %lld targets",
                 static_cast<long long>(inputs.cols()), static_cast<long long>(targets.cols()));
    PGGPM_ENSURE(inputs.allFinite(), "MarginalLikelihood: an input is NaN or infinite");
    PGGPM_ENSURE(targets.allFinite(), "MarginalLikelihood: a target is NaN or infinite");
  }

  Eigen::Index points() const { return points_.rows(); }
  Eigen::Index input_dim() const { return points_.cols(); }
  Eigen::Index output_dim() const { return targets_.cols(); }

  /// log p(Y | X, θ) into `value` and, when `gradient` is not null, ∂/∂θ into it (sized
  /// like θ). Returns false, leaving both untouched, when K is not positive definite or the
  /// result is not finite. θ's parameters must be valid for the kernel (kernel.hpp) and
  /// σn² in (0, 1e12].
  bool evaluate(const GPHyperparameters& h, double& value, Eigen::VectorXd* gradient = nullptr) {
    PGGPM_ENSURE(std::isfinite(h.noise_variance) && h.noise_variance > 0 && h.noise_variance <= 1e12,
                 "MarginalLikelihood: noise_variance must be in (0, 1e12], got %g", h.noise_variance);
    const SquaredExponentialKernel<Eigen::Dynamic, double> kernel(h.kernel, input_dim());
    const Eigen::Index n = points(), D = output_dim(), L = h.kernel.length_scales.size();
    kf_ = kernel.gram(points_);
    k_ = kf_;
    k_.diagonal().array() += h.noise_variance;
    llt_.compute(k_);
    if (llt_.info() != Eigen::Success) return false;
    const auto& lower = llt_.matrixLLT();
    if (!(lower.diagonal().array() > 0).all()) return false;
    a_ = llt_.solve(targets_);  // n × D: α_o = K⁻¹ y_o
    const double log_det = 2 * lower.diagonal().array().log().sum();
    const double v = -0.5 * (targets_.array() * a_.array()).sum() - 0.5 * static_cast<double>(D) * log_det -
                     0.5 * static_cast<double>(n * D) * std::log(2 * kPi);
    if (!std::isfinite(v)) return false;
    if (gradient) {
      // W = Σ_o α_o α_oᵀ − D K⁻¹; ∂/∂θ_j = ½ tr(W ∂K/∂θ_j) = ½ Σ_ik W_ik (∂K/∂θ_j)_ik.
      w_.setIdentity(n, n);
      llt_.solveInPlace(w_);
      w_ *= -static_cast<double>(D);
      w_.noalias() += a_ * a_.transpose();
      g_.setZero(L + 2);
      g_[0] = 0.5 * (w_.array() * kf_.array()).sum();   // ∂K/∂log α = K_f
      g_[L + 1] = 0.5 * h.noise_variance * w_.trace();  // ∂K/∂log σn² = σn² I
      // ∂K_ik/∂log l_d = K_f,ik (x_id − x_kd)² / l_d² (summed over d when isotropic).
      for (Eigen::Index d = 0; d < input_dim(); ++d) {
        const double l = L == 1 ? h.kernel.length_scales[0] : h.kernel.length_scales[d];
        double s = 0;
        for (Eigen::Index k = 0; k < n; ++k) {
          const double xk = points_(k, d);
          double col = 0;
          for (Eigen::Index i = 0; i < n; ++i) {
            const double diff = points_(i, d) - xk;
            col += w_(i, k) * kf_(i, k) * diff * diff;
          }
          s += col;
        }
        g_[L == 1 ? 1 : 1 + d] += 0.5 * s / (l * l);
      }
      if (!g_.allFinite()) return false;
      *gradient = g_;
    }
    value = v;
    return true;
  }

 private:
  static constexpr double kPi = 3.14159265358979323846;
  Eigen::MatrixXd points_;   // n × d
  Eigen::MatrixXd targets_;  // n × D
  Eigen::MatrixXd kf_, k_, a_, w_;
  Eigen::VectorXd g_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace pggpm::gp
