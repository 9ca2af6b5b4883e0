// SPDX-License-Identifier: MIT
#pragma once
// The transition GP of the deployment checks, in one place for both sides: the
// Cortex-M4F image (embedded/cortex_m4/gp.cpp) runs it on the recorded Pendulum
// transitions (data/embedded/pendulum_transitions.f32) and prints its predictions, and
// pggpm_compare_gp (embedded/compare_gp.cpp) runs the same code with this build's
// library and compares.
//
// The model: SparseOnlineGP<3, 1, 3, float, kBudget> on x = [cos θ, sin θ, θ̇, u], learning
// Δs = s' − s, its buffers inside the object (no heap), built from settings and a kernel
// (no VectorXd). The procedure: add the first kAdds transitions in order, then predict
// the mean and latent variance at every recorded input (the added ones and the held-out
// rest).
#include <cstdint>

#include "pggpm/gp/sparse_online_gp.hpp"

namespace pggpm::embedded {

/// Largest basis: 2·(kBudget + 1)² floats for K's factor and Σ, 8.7 KiB at 32.
inline constexpr int kGPBudget = 32;
using TransitionGP = gp::SparseOnlineGP<3, 1, 3, float, kGPBudget>;
/// The same model in double: the host's measure of float's own rounding (compare_gp.cpp).
using TransitionGPDouble = gp::SparseOnlineGP<3, 1, 3, double, kGPBudget>;
/// Floats per recorded transition: observation (3), action (1), next observation (3).
inline constexpr int kTransitionFloats = 7;
/// Transitions added (the rest of the recording is only predicted).
inline constexpr std::uint32_t kGPAdds = 400;

/// α = 1, one length-scale per input: the pendulum's cos θ and sin θ span [−1, 1], θ̇
/// [−8, 8], u [−2, 2].
template <class GP = TransitionGP>
typename GP::Kernel transition_gp_kernel() {
  static constexpr double kLengthScales[4] = {0.5, 0.5, 2.0, 1.0};
  return typename GP::Kernel(1.0, kLengthScales, 4);
}

inline gp::SparseOnlineGPSettings transition_gp_settings() {
  gp::SparseOnlineGPSettings s;
  s.budget = kGPBudget;
  s.noise_variance = 1e-4;
  // δ² ≥ 1e-2·α for a new basis point keeps every diagonal entry of K's factor ≥ 0.1·√α
  // (the default 1e-8 would admit pivots near float's rounding level, where two targets'
  // last-bit differences decide which samples join the basis).
  s.novelty_threshold = 1e-2;
  // A full basis takes a novel sample and drops its least useful point (the removal
  // path runs on the target too).
  s.budget_full = gp::BudgetPolicy::kReplace;
  s.drift_check_interval = 0;
  return s;
}

/// x and y of recorded transition t (kTransitionFloats floats; Δs in float).
template <class GP>
void transition_sample(const float* t, typename GP::Input& x, typename GP::Output& y) {
  using S = typename GP::Scalar;
  x << S(t[0]), S(t[1]), S(t[2]), S(t[3]);
  y << S(t[4] - t[0]), S(t[5] - t[1]), S(t[6] - t[2]);
}

/// How many adds ended each way (indexed by gp::AddOutcome).
struct AddTally {
  std::uint32_t outcomes[4] = {0, 0, 0, 0};
};

/// Adds transitions [0, count) in order.
template <class GP>
AddTally add_transitions(GP& gp, const float* transitions, std::uint32_t count) {
  AddTally tally;
  typename GP::Input x;
  typename GP::Output y;
  for (std::uint32_t k = 0; k < count; ++k) {
    transition_sample<GP>(transitions + k * kTransitionFloats, x, y);
    ++tally.outcomes[static_cast<int>(gp.add(x, y).outcome)];
  }
  return tally;
}

/// The predictive mean of Δs at transition t's input; returns the latent variance.
template <class GP>
typename GP::Scalar predict_transition(const GP& gp, const float* t, typename GP::Output& mean) {
  typename GP::Input x;
  typename GP::Output y;
  transition_sample<GP>(t, x, y);
  return gp.predict(x, mean);
}

}  // namespace pggpm::embedded
