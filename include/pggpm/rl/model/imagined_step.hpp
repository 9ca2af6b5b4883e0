// SPDX-License-Identifier: MIT
#pragma once
// One imagined transition from a model's prediction (docs/spec.md §5.2): the step that
// the rollouts into R_gp (imaginary_rollout.hpp) and the value-expanded critic targets
// (value_expansion.hpp) share, so both imagine the same way.
//
//   given x (stored), a (stored), the model's mean m and variance v of x', and (learned
//   reward) its mean r̂ and variance w of r:
//   too uncertain  if the variance gate is on and v > max_variance or (learned reward)
//                  w > max_variance: nothing is imagined
//   x' ← m (+ √v ⊙ ε' when sampling)
//   r  ← r̂ (+ √w ε'' when sampling), or Env::reward(x, a) (known reward)
//   invalid        if x' or r is not finite
//   x' ← Env::project_observation(x') (if the environment has it and projection is on),
//        then rounded to the stored precision Scalar
//   r  ← Env::transition_reward(x, a, x') (known reward, environments that have only that)
//   r  ← r + min(β √v, cap) (the optimism bonus, when β = optimism > 0: docs/spec.md §5.7)
//   invalid        if r is beyond Scalar's range
//   terminal       Env::terminal_observation(x') (false without that hook)
//
// Roundings to Scalar go through fp::opaque (core/fp.hpp): GCC's vectoriser may otherwise
// drop them, and then the transition stored (in Scalar) would not be the one scored.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/fp.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/envs/environment.hpp"

namespace pggpm::rl::model {

/// Where an imagined transition's reward comes from (docs/spec.md §5.2), the one reward
/// setting of the model part (ModelAugmentationConfig::reward_source), shared by the
/// rollouts (§5.2) and value expansion (§5.4).
enum class RewardSource : std::uint8_t {
  kAuto = 0,     ///< the environment's known reward if it has one, else the learned one
  kKnown = 1,    ///< Env::reward(s, a) or Env::transition_reward(s, a, s'): it must have one
  kLearned = 2,  ///< the model's reward (the paper's reward GP)
};

/// Whether `source` means the learned reward for environment Env: the one check that the
/// environment can give the reward asked for (a known reward needs Env::reward or
/// Env::transition_reward, envs/environment.hpp).
template <class Env>
bool learns_reward(RewardSource source) {
  constexpr bool known = envs::has_known_reward_v<Env> || envs::has_transition_reward_v<Env>;
  PGGPM_ENSURE(static_cast<unsigned>(source) <= 2, "reward_source: unknown value %u", static_cast<unsigned>(source));
  PGGPM_ENSURE(known || source != RewardSource::kKnown,
               "reward_source is 'known', but this environment has no known reward (Env::reward or "
               "Env::transition_reward): use 'learned' (the reward model) or 'auto'");
  return source == RewardSource::kLearned || !known;
}

/// How one imagined step ended.
enum class ImaginedStatus : std::uint8_t {
  kStored,        ///< a transition; the branch may go on
  kTerminal,      ///< a transition into a terminal observation; the branch ends
  kTooUncertain,  ///< a predictive variance passed the bound; nothing imagined
  kInvalid,       ///< the prediction was not finite (in Scalar); nothing imagined
};

/// Counts of imagined steps over many branches (a rollout batch, a value expansion).
struct ImaginedStats {
  std::uint64_t transitions = 0;       ///< imagined transitions (stored or terminal)
  std::uint64_t stopped_variance = 0;  ///< branches stopped by the variance bound
  std::uint64_t stopped_invalid = 0;   ///< branches stopped by a non-finite prediction
  std::uint64_t terminated = 0;        ///< branches ended by a terminal observation

  /// Counts one step's outcome; true when it imagined a transition (the branch's
  /// transition exists; a terminal one ends the branch after it).
  bool count(ImaginedStatus status) {
    switch (status) {
      case ImaginedStatus::kTooUncertain: ++stopped_variance; return false;
      case ImaginedStatus::kInvalid: ++stopped_invalid; return false;
      case ImaginedStatus::kTerminal: ++terminated; break;
      case ImaginedStatus::kStored: break;
    }
    ++transitions;
    return true;
  }

  ImaginedStats& operator+=(const ImaginedStats& o) {
    transitions += o.transitions;
    stopped_variance += o.stopped_variance;
    stopped_invalid += o.stopped_invalid;
    terminated += o.terminated;
    return *this;
  }
};

/// The settings of the step.
struct ImaginedStepRule {
  bool learned_reward = false;  ///< the model's reward (else the environment's known one)
  bool gate = false;            ///< apply max_variance
  double max_variance = 0;
  bool project = true;       ///< Env::project_observation, when the environment has it
  Pcg64* sampler = nullptr;  ///< sample the predictive Gaussians from it (null: the means)
  double optimism = 0;       ///< β of the bonus min(β √v, cap) on the reward (0: none)
  double optimism_cap = std::numeric_limits<double>::infinity();  ///< its largest value
};

template <class Scalar>
inline double stored_value(double v) {
  return static_cast<double>(fp::opaque(static_cast<Scalar>(v)));
}

/// One imagined transition (x, a, r, x', terminal).
template <class Env>
struct ImaginedTransition {
  typename Env::Observation s, s_next;
  typename Env::Action a;
  double reward = 0;
};

/// The step above for one branch: x and a are its stored observation and action, mean
/// its predicted x' (S entries), variance / reward_mean / reward_variance the model's
/// other outputs (read only where the rule needs them). Fills `out` unless too uncertain.
template <class Env, class Scalar, class X, class A, class M>
ImaginedStatus imagine_step(const ImaginedStepRule& rule, const Eigen::MatrixBase<X>& x, const Eigen::MatrixBase<A>& a,
                            const Eigen::MatrixBase<M>& mean, double variance, double reward_mean,
                            double reward_variance, ImaginedTransition<Env>& out) {
  constexpr int S = Env::kObservationDim, NA = Env::kActionDim;
  if (rule.gate && (variance > rule.max_variance || (rule.learned_reward && reward_variance > rule.max_variance)))
    return ImaginedStatus::kTooUncertain;
  for (int i = 0; i < S; ++i) {
    out.s[i] = x.coeff(i);
    double m = mean.coeff(i);
    if (rule.sampler) m += std::sqrt(std::max(variance, 0.0)) * rule.sampler->normal();
    out.s_next[i] = m;
  }
  for (int i = 0; i < NA; ++i) out.a[i] = a.coeff(i);
  double r = 0;
  if (rule.learned_reward) {
    r = reward_mean;
    if (rule.sampler) r += std::sqrt(std::max(reward_variance, 0.0)) * rule.sampler->normal();
  } else {
    if constexpr (envs::has_known_reward_v<Env>) r = Env::reward(out.s, out.a);
  }
  if (!out.s_next.allFinite() || !std::isfinite(r)) return ImaginedStatus::kInvalid;
  if constexpr (envs::has_observation_projection_v<Env>)
    if (rule.project) Env::project_observation(out.s_next);
  for (int i = 0; i < S; ++i) out.s_next[i] = stored_value<Scalar>(out.s_next[i]);
  if constexpr (!envs::has_known_reward_v<Env> && envs::has_transition_reward_v<Env>)
    if (!rule.learned_reward && out.s_next.allFinite()) r = Env::transition_reward(out.s, out.a, out.s_next);
  if (rule.optimism > 0) r += std::min(rule.optimism * std::sqrt(std::max(variance, 0.0)), rule.optimism_cap);
  // A prediction beyond Scalar's range (finite in double) is as unusable as NaN.
  if (!out.s_next.allFinite() || !std::isfinite(stored_value<Scalar>(r))) return ImaginedStatus::kInvalid;
  out.reward = r;
  bool terminal = false;
  if constexpr (envs::has_terminal_observation_v<Env>) terminal = Env::terminal_observation(out.s_next);
  return terminal ? ImaginedStatus::kTerminal : ImaginedStatus::kStored;
}

}  // namespace pggpm::rl::model
