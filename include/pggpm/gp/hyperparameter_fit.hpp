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
  /// Bounds (inside the kernel's valid ranges, gp/kernel.hpp).
  double min_length_scale = 1e-2, max_length_scale = 1e3;
  double min_signal_variance = 1e-4, max_signal_variance = 1e4;
  double min_noise_variance = 1e-6, max_noise_variance = 1e2;
  /// Stop when the projected gradient of −log p / (n·D) is below this (∞-norm).
  double gradient_tolerance = 1e-6;

  void validate() const {
    PGGPM_ENSURE(max_iterations >= 1 && max_iterations <= 100000,
                 "HyperparameterFitConfig.max_iterations must be in [1, 100000] (got %d)", max_iterations);
    PGGPM_ENSURE(restarts >= 0 && restarts <= 100, "HyperparameterFitConfig.restarts must be in [0, 100] (got %d)",
                 restarts);
    check_range(min_length_scale, max_length_scale, 1e-6, 1e6, "length_scale");
    check_range(min_signal_variance, max_signal_variance, 1e-12, 1e12, "signal_variance");
    check_range(min_noise_variance, max_noise_variance, 1e-12, 1e12, "noise_variance");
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
  int iterations = 0;   ///< L-BFGS-B iterations over all starts
  int evaluations = 0;  ///< likelihood + gradient evaluations
  int failed_evaluations = 0;  ///< of them, K not positive definite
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
  Eigen::VectorXd lb(L + 2), ub(L + 2);
  lb[0] = std::log(config.min_signal_variance);
  ub[0] = std::log(config.max_signal_variance);
  lb.segment(1, L).setConstant(std::log(config.min_length_scale));
  ub.segment(1, L).setConstant(std::log(config.max_length_scale));
  lb[L + 1] = std::log(config.min_noise_variance);
  ub[L + 1] = std::log(config.max_noise_variance);
  PGGPM_ENSURE(start.to_log().allFinite(), "fit_hyperparameters: the start holds a non-positive or non-finite value");
  const Eigen::VectorXd theta0 = start.to_log().cwiseMax(lb).cwiseMin(ub);
  const double scale = 1.0 / static_cast<double>(ml.points() * ml.output_dim());

  HyperparameterFitResult result;
  result.hyperparameters = GPHyperparameters::from_log(theta0);
  double best = std::numeric_limits<double>::infinity();  // of the minimised objective
  Eigen::VectorXd best_theta = theta0, grad;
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
    if (f < best) {
      best = f;
      best_theta = theta;
    }
    return f;
  };
  {
    Eigen::VectorXd g(L + 2);
    const double f0 = objective(theta0, g);
    if (f0 < std::numeric_limits<double>::max() / 8) result.initial_log_likelihood = -f0 / scale;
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
      result.iterations += solver.minimize(objective, theta, fx, lb, ub);
    } catch (const std::exception&) {
      // The line search gave up: this start ends at the best point it evaluated.
    }
  }
  if (best < std::numeric_limits<double>::infinity()) {
    result.ok = true;
    result.hyperparameters = GPHyperparameters::from_log(best_theta);
    result.log_likelihood = -best / scale;
  }
  return result;
}

}  // namespace pggpm::gp
