// SPDX-License-Identifier: MIT
#pragma once
// Type-II maximum likelihood: the kernel (α, length-scales) and the noise σn² that
// maximise the log marginal likelihood of the data (gp/marginal_likelihood.hpp,
// docs/spec.md §4.9), by L-BFGS-B (LBFGSpp, header-only on Eigen; Debian liblbfgspp-dev)
// in log parameters within box bounds, from the given start and optionally from a few
// seeded perturbations of it. Deterministic: the same data and start give the same
// result, bit for bit. Not a hot path (O(n³) per evaluation).
//
// The optimiser minimises −log p / (n·D) (per-entry, so its tolerances do not depend on
// n). Every evaluated point is tracked: the result is the best valid one seen, also when
// the line search gives up (LBFGSpp reports that by throwing; it is caught here and ends
// that start).

#if !__has_include(<LBFGSB.h>)
#error "gp/hyperparameter_fit.hpp needs LBFGSpp's LBFGSB.h (Debian: apt-get install liblbfgspp-dev)"
#endif

#include <LBFGSB.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/gp/marginal_likelihood.hpp"

namespace pggpm::gp {

struct HyperparameterFitConfig {
  /// L-BFGS-B iterations per start.
  int max_iterations = 100;
  /// Extra starts: the given start with every log-parameter moved by U(−1, 1) (seeded).
  int restarts = 0;
  std::uint64_t seed = 0;
  /// Bounds. Length-scales in input units; α and σn² relative to the targets' mean square
  /// v = ‖Y‖² / (nD) (1 when every target is 0), so that they hold in any target units:
  /// α ∈ [min, max]·v, σn² ∈ [min, max]·v. Their ratio bounds cond(K) ≤ 1 + nα/σn², and
  /// the sparse GP's updates lose accuracy when α/σn² is large (docs/measurements.md §5).
  double min_length_scale = 1e-2, max_length_scale = 1e3;
  double min_signal_variance = 1e-3, max_signal_variance = 1e2;
  double min_noise_variance = 1e-6, max_noise_variance = 1.0;
  /// Stop when the projected gradient of −log p / (n·D) is below this (∞-norm).
  double gradient_tolerance = 1e-5;

  void validate() const {
    PGGPM_ENSURE(max_iterations >= 1 && max_iterations <= 100000,
                 "HyperparameterFitConfig.max_iterations must be in [1, 100000] (got %d)", max_iterations);
    PGGPM_ENSURE(restarts >= 0 && restarts <= 100, "HyperparameterFitConfig.restarts must be in [0, 100] (got %d)",
                 restarts);
    check_range(min_length_scale, max_length_scale, 1e-6, 1e6, "length_scale");
    check_range(min_signal_variance, max_signal_variance, 1e-12, 1e6, "signal_variance");
    check_range(min_noise_variance, max_noise_variance, 1e-12, 1e6, "noise_variance");
    PGGPM_ENSURE(std::isfinite(gradient_tolerance) && gradient_tolerance > 0,
                 "HyperparameterFitConfig.gradient_tolerance must be > 0 (got %g)", gradient_tolerance);
  }

 private:
  static void check_range(double lo, double hi, double lo_limit, double hi_limit, const char* what) {
    PGGPM_ENSURE(std::isfinite(lo) && std::isfinite(hi) && lo >= lo_limit && hi <= hi_limit && lo <= hi,
                 "HyperparameterFitConfig: %s bounds [%g, %g] must satisfy %g <= min <= max <= %g", what, lo, hi,
                 lo_limit, hi_limit);
  }
};

struct HyperparameterFitResult {
  GPHyperparameters hyperparameters;  ///< the best found (the clamped start if nothing better)
  double log_likelihood = -std::numeric_limits<double>::infinity();          ///< at hyperparameters
  double initial_log_likelihood = -std::numeric_limits<double>::infinity();  ///< at the clamped start
  int evaluations = 0;         ///< likelihood + gradient evaluations over all starts
  int failed_evaluations = 0;  ///< of them, K not positive definite
  /// ∞-norm of the projected gradient of −log p / (n·D) at hyperparameters (0 at a
  /// stationary point or where every non-zero component pushes against its bound).
  double projected_gradient = std::numeric_limits<double>::infinity();
  /// projected_gradient is within the configured gradient_tolerance.
  bool converged = false;
  /// False when not one evaluation succeeded (then hyperparameters is the clamped start).
  bool ok = false;
};

/// Maximises log p(Y | X, θ) over θ within `config`'s bounds from `start` (whose number of
/// length-scales, 1 or d, is kept). `inputs` d × n, `targets` D × n, as MarginalLikelihood.
inline HyperparameterFitResult fit_hyperparameters(const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& targets,
                                                   const GPHyperparameters& start,
                                                   const HyperparameterFitConfig& config = {}) {
  config.validate();
  MarginalLikelihood ml(inputs, targets);
  const Eigen::Index L = start.kernel.length_scales.size();
  PGGPM_ENSURE(L == 1 || L == ml.input_dim(),
               "fit_hyperparameters: %lld start length-scales for %lld-dimensional inputs (expected 1 or %lld)",
               static_cast<long long>(L), static_cast<long long>(ml.input_dim()),
               static_cast<long long>(ml.input_dim()));
  const double mean_square = targets.squaredNorm() / static_cast<double>(ml.points() * ml.output_dim());
  const double v = mean_square > 0 ? mean_square : 1.0;
  Eigen::VectorXd lb(L + 2), ub(L + 2);
  lb[0] = std::log(config.min_signal_variance * v);
  ub[0] = std::log(config.max_signal_variance * v);
  lb.segment(1, L).setConstant(std::log(config.min_length_scale));
  ub.segment(1, L).setConstant(std::log(config.max_length_scale));
  lb[L + 1] = std::log(config.min_noise_variance * v);
  ub[L + 1] = std::log(config.max_noise_variance * v);
  PGGPM_ENSURE(lb.allFinite() && ub.allFinite() && ub[0] <= std::log(1e12) && ub[L + 1] <= std::log(1e12),
               "fit_hyperparameters: the targets' mean square %g puts the variance bounds outside (0, 1e12]", v);
  PGGPM_ENSURE(start.to_log().allFinite(), "fit_hyperparameters: the start holds a non-positive or non-finite value");
  const Eigen::VectorXd theta0 = start.to_log().cwiseMax(lb).cwiseMin(ub);
  const double scale = 1.0 / static_cast<double>(ml.points() * ml.output_dim());

  HyperparameterFitResult result;
  result.hyperparameters = GPHyperparameters::from_log(theta0);
  double best = std::numeric_limits<double>::infinity();  // of the minimised objective
  double best_value = -best, first_value = -best;         // log p there, and at the start
  Eigen::VectorXd best_theta = theta0, best_grad = Eigen::VectorXd::Zero(L + 2), grad;
  // The objective: −log p · scale and its gradient; a failed evaluation is +large, and its
  // gradient points back towards the start (the optimiser then shortens its step).
  auto objective = [&](const Eigen::VectorXd& theta, Eigen::VectorXd& g) -> double {
    ++result.evaluations;
    double v = 0;
    const GPHyperparameters h = GPHyperparameters::from_log(theta);
    if (!ml.evaluate(h, v, &grad)) {
      ++result.failed_evaluations;
      g = theta - theta0;
      return std::numeric_limits<double>::max() / 4;
    }
    const double f = -v * scale;
    g = -grad * scale;
    if (result.evaluations == 1) first_value = v;
    if (f < best) {
      best = f;
      best_value = v;
      best_theta = theta;
      best_grad = g;
    }
    return f;
  };
  {
    Eigen::VectorXd g(L + 2);
    objective(theta0, g);
    result.initial_log_likelihood = first_value;
  }
  LBFGSpp::LBFGSBParam<double> param;
  param.max_iterations = config.max_iterations;
  param.epsilon = config.gradient_tolerance;
  param.epsilon_rel = 0;
  param.max_linesearch = 40;
  Pcg64 rng(config.seed);
  for (int s = 0; s <= config.restarts; ++s) {
    Eigen::VectorXd theta = theta0;
    if (s > 0)
      for (Eigen::Index i = 0; i < theta.size(); ++i)
        theta[i] = std::min(ub[i], std::max(lb[i], theta0[i] + rng.uniform(-1.0, 1.0)));
    LBFGSpp::LBFGSBSolver<double> solver(param);
    double fx = 0;
    try {
      solver.minimize(objective, theta, fx, lb, ub);
    } catch (const std::exception&) {
      // The line search gave up: this start ends at the best point it evaluated.
    }
  }
  if (best < std::numeric_limits<double>::infinity()) {
    result.ok = true;
    result.hyperparameters = GPHyperparameters::from_log(best_theta);
    result.log_likelihood = best_value;
    // P(θ − g) − θ, the projected gradient L-BFGS-B's convergence test uses.
    const Eigen::VectorXd step = (best_theta - best_grad).cwiseMax(lb).cwiseMin(ub) - best_theta;
    result.projected_gradient = step.cwiseAbs().maxCoeff();
    result.converged = result.projected_gradient <= config.gradient_tolerance;
  }
  return result;
}

}  // namespace pggpm::gp
