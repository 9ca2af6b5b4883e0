// SPDX-License-Identifier: MIT
#pragma once
// Imaginary rollouts (paper Algorithm 2, lines 13–15; docs/spec.md §5.2): from a
// batch of real start observations, act with the current actor plus exploration noise,
// let a model predict the next observation (and the reward, unless the environment's
// known reward is used), and store every imagined transition in a replay buffer (R_gp).
//
//   x_0 ← starts                                  (n branches, S×n)
//   for t = 0 .. k−1, over the branches still alive:
//     a_t ← clip(π(x_t) + σ ⊙ ε, low, high)        ε ~ N(0, I), one draw per branch and
//                                                  action dimension, branch order
//     (m, v, r̂, w) ← M.predict(x_t, a_t)          mean / variance of x_{t+1} and r
//     stop the branch (store nothing) if v > max_variance or (reward model) w >
//       max_variance, or the prediction is not finite (in Scalar)
//     x_{t+1} ← m (+ √v ⊙ ε' when sampling)        then Env::project_observation
//     r_t ← Env::reward(x_t, a_t) or Env::transition_reward(x_t, a_t, x_{t+1}) (known
//           reward)                                or r̂ (+ √w ε'' when sampling)
//           + min(β √v, cap)                       (optimism β > 0: exploration)
//     d_t ← Env::terminal_observation(x_{t+1})     (false without that hook)
//     R_gp ← R_gp ∪ {(x_t, a_t, r_t, x_{t+1}, terminated = d_t)}; a terminal branch stops
//
// The environment's hooks (envs/environment.hpp) are each optional: without
// Env::reward or Env::transition_reward the known reward cannot be used (the constructor
// rejects RewardSource::kKnown, imagined_step.hpp's learns_reward) and the reward model
// scores every transition; without Env::project_observation
// predictions are stored as predicted; without Env::terminal_observation imagined
// transitions are never terminal (Pendulum never terminates). A termination the
// observation does not show (the lander's crash) is not imagined: that would need a
// termination model, which the paper does not have.
//
// Precision. The replay buffer stores `Scalar` (float by default). Actions and predicted
// observations are rounded to Scalar before they are used (through fp::opaque, which the
// compiler cannot drop), so the stored transition is exactly the one that was simulated
// and the next step starts from exactly the stored s'. The step after the prediction is
// imagine_step (imagined_step.hpp), shared with value expansion.
//
// The model is a rollout model (concepts.hpp).
//
// The actor is any callable `actor(const Eigen::Ref<const Eigen::MatrixXd>& obs (S×n),
// Eigen::Ref<Eigen::MatrixXd> actions (A×n))`; rl::DDPGActor (ddpg_actor.hpp) adapts the agent's
// batched actor to it.
//
// run() allocates nothing after construction (given an allocation-free model and actor).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/envs/environment.hpp"
#include "pggpm/rl/config_limits.hpp"
#include "pggpm/rl/model/concepts.hpp"
#include "pggpm/rl/model/imagined_step.hpp"
#include "pggpm/rl/replay_buffer.hpp"

namespace pggpm::rl::model {

/// Settings of one batch of k-step rollouts (ModelAugmentationConfig::rollout).
struct ImaginaryRolloutConfig {
  /// k, model steps per branch (docs/measurements.md, docs/deviations.md).
  int horizon = 1;
  /// MBPO's rollout-length schedule: k grows linearly from `horizon` at the first fit to
  /// `max_horizon` at fit 1 + horizon_schedule_fits, and stays there
  /// (ModelAugmentation::horizon()). max_horizon ≤ horizon: k is fixed.
  int max_horizon = 0;
  int horizon_schedule_fits = 10;
  /// Exploration noise σ as a fraction of the action half-range (as TrainingConfig's
  /// noise_sigma): 0.1, rl-zoo Pendulum / cleanrl.
  double noise_sigma = 0.1;
  /// Sample the predicted observation (and reward) from the predictive Gaussian instead
  /// of using the mean. The paper does not say; the mean is the default.
  bool sample_predictions = false;
  /// A branch stops (the transition is dropped) when a predictive variance exceeds this
  /// bound. ∞: never.
  double max_variance = std::numeric_limits<double>::infinity();
  /// Map predictions back to valid observations with Env::project_observation
  /// (cos² + sin² = 1, |θ̇| ≤ 8 for Pendulum).
  bool project = true;
  /// Exploration from the model's uncertainty (docs/spec.md §5.7): every imagined reward
  /// gets the bonus min(β √v, optimism_cap), v the model's predictive variance of x'
  /// (GPRolloutModel: the largest entry's, in observation units), so the critic values the
  /// transitions the model does not know yet and the actor is drawn towards them. Costs
  /// the variance at every imagined step. 0: off (the paper).
  double optimism = 0;
  /// Real steps over which β halves (ModelAugmentation::optimism(): β₀ 2^(−n/h) after n
  /// real transitions, docs/spec.md §5.7), so that the pull towards the unknown gives way
  /// to the task's reward once the model has had time to find it. 0: β stays β₀.
  double optimism_half_life = 0;
  /// The largest bonus of one imagined step (the bonus is min(β √v, cap)): a young model's
  /// variance is large everywhere, and an unbounded bonus then outweighs the task's reward
  /// by orders of magnitude and drives the critic's values far beyond any return
  /// (docs/measurements.md §7). ∞: no bound.
  double optimism_cap = std::numeric_limits<double>::infinity();

  void validate() const {
    constexpr int kMax = ConfigLimits::kMaxHorizon;
    PGGPM_ENSURE(horizon >= 1 && horizon <= kMax, "ImaginaryRolloutConfig.horizon must be in [1, %d] (got %d)", kMax,
                 horizon);
    PGGPM_ENSURE(max_horizon >= 0 && max_horizon <= kMax,
                 "ImaginaryRolloutConfig.max_horizon must be in [0, %d] (got %d)", kMax, max_horizon);
    PGGPM_ENSURE(horizon_schedule_fits >= 1, "ImaginaryRolloutConfig.horizon_schedule_fits must be >= 1 (got %d)",
                 horizon_schedule_fits);
    PGGPM_ENSURE(noise_sigma >= 0 && std::isfinite(noise_sigma),
                 "ImaginaryRolloutConfig.noise_sigma must be finite and >= 0 (got %g)", noise_sigma);
    PGGPM_ENSURE(max_variance > 0 && !std::isnan(max_variance),
                 "ImaginaryRolloutConfig.max_variance must be > 0 (got %g)", max_variance);
    PGGPM_ENSURE(optimism >= 0 && std::isfinite(optimism),
                 "ImaginaryRolloutConfig.optimism must be finite and >= 0 (got %g)", optimism);
    PGGPM_ENSURE(optimism_half_life >= 0 && std::isfinite(optimism_half_life),
                 "ImaginaryRolloutConfig.optimism_half_life must be finite and >= 0 (got %g)", optimism_half_life);
    PGGPM_ENSURE(optimism_cap >= 0 && !std::isnan(optimism_cap),
                 "ImaginaryRolloutConfig.optimism_cap must be >= 0 (got %g)", optimism_cap);
  }
};

/// What one run() did (transitions: those stored in the replay buffer).
using RolloutStats = ImaginedStats;

/// k-step model rollouts for environment Env (using whichever of Env::reward,
/// Env::project_observation and Env::terminal_observation it has), storing into a
/// ReplayBuffer<Scalar>.
template <class Env, class Scalar = float>
class ImaginaryRollout {
 public:
  static constexpr int S = Env::kObservationDim;
  static constexpr int A = Env::kActionDim;
  using Observation = typename Env::Observation;
  using Action = typename Env::Action;
  using Index = Eigen::Index;

  /// Buffers for up to `max_branches` start states per run(); the rewards from `reward`
  /// (ModelAugmentationConfig::reward_source; kKnown needs a known reward of Env).
  ImaginaryRollout(const ImaginaryRolloutConfig& config, const Eigen::VectorXd& action_low,
                   const Eigen::VectorXd& action_high, Index max_branches, RewardSource reward = RewardSource::kAuto)
      : config_((config.validate(), config)), max_branches_(max_branches), learned_reward_(learns_reward<Env>(reward)) {
    PGGPM_ENSURE(action_low.size() == A && action_high.size() == A,
                 "ImaginaryRollout: action bounds have %lld/%lld entries, the environment has %d",
                 static_cast<long long>(action_low.size()), static_cast<long long>(action_high.size()), A);
    PGGPM_ENSURE(action_low.allFinite() && action_high.allFinite() && (action_high.array() > action_low.array()).all(),
                 "ImaginaryRollout: action bounds must be finite with high > low");
    PGGPM_ENSURE(max_branches >= 1, "ImaginaryRollout: max_branches must be at least 1 (got %lld)",
                 static_cast<long long>(max_branches));
    low_ = action_low;
    high_ = action_high;
    sigma_ = config.noise_sigma * (action_high - action_low) / 2;
    x_ = Eigen::MatrixXd::Zero(S, max_branches);
    a_ = Eigen::MatrixXd::Zero(A, max_branches);
    next_ = Eigen::MatrixXd::Zero(S, max_branches);
    next_var_ = Eigen::RowVectorXd::Zero(max_branches);
    reward_ = Eigen::RowVectorXd::Zero(max_branches);
    reward_var_ = Eigen::RowVectorXd::Zero(max_branches);
  }

  const ImaginaryRolloutConfig& config() const { return config_; }
  Index max_branches() const { return max_branches_; }
  /// Whether the rewards are the model's (else the environment's known reward).
  bool learned_reward() const { return learned_reward_; }

  /// Rolls `model` forward config().horizon steps from each column of `starts` (S×n,
  /// n ≤ max_branches()), acting with `actor`, drawing noise (and samples) from `rng`,
  /// and adds every imagined transition to `out`, step-major (all branches' first
  /// transitions, then the second ones, ...; branch order kept).
  template <class Model, class Actor>
  RolloutStats run(const Eigen::Ref<const Eigen::MatrixXd>& starts, Actor&& actor, Model& model, Pcg64& rng,
                   ReplayBuffer<Scalar>& out) {
    return run(starts, std::forward<Actor>(actor), model, rng, out, config_.horizon);
  }

  /// The same with `horizon` model steps per branch (a schedule's current k).
  template <class Model, class Actor>
  RolloutStats run(const Eigen::Ref<const Eigen::MatrixXd>& starts, Actor&& actor, Model& model, Pcg64& rng,
                   ReplayBuffer<Scalar>& out, int horizon) {
    return run(starts, std::forward<Actor>(actor), model, rng, out, horizon, config_.optimism);
  }

  /// The same with the bonus β = `optimism` (a schedule's current β,
  /// ModelAugmentation::optimism()).
  template <class Model, class Actor>
  RolloutStats run(const Eigen::Ref<const Eigen::MatrixXd>& starts, Actor&& actor, Model& model, Pcg64& rng,
                   ReplayBuffer<Scalar>& out, int horizon, double optimism) {
    PGGPM_ENSURE(horizon >= 1 && horizon <= ConfigLimits::kMaxHorizon,
                 "ImaginaryRollout::run: horizon must be in [1, %d] (got %d)", ConfigLimits::kMaxHorizon, horizon);
    PGGPM_ENSURE(optimism >= 0 && std::isfinite(optimism),
                 "ImaginaryRollout::run: optimism must be finite and >= 0 (got %g)", optimism);
    static_assert(is_rollout_model_v<Model>, "Model must be a rollout model (rl/model/concepts.hpp)");
    PGGPM_ENSURE(starts.rows() == S && starts.cols() <= max_branches_,
                 "ImaginaryRollout::run: starts are %lldx%lld, expected %d rows and at most %lld columns",
                 static_cast<long long>(starts.rows()), static_cast<long long>(starts.cols()), S,
                 static_cast<long long>(max_branches_));
    PGGPM_ENSURE(out.observation_dim() == S && out.action_dim() == A,
                 "ImaginaryRollout::run: the replay buffer holds %lld/%lld-dimensional transitions, the environment "
                 "%d/%d",
                 static_cast<long long>(out.observation_dim()), static_cast<long long>(out.action_dim()), S, A);
    PGGPM_ENSURE(starts.allFinite(), "ImaginaryRollout::run: start observations contain NaN or infinity");
    RolloutStats stats;
    Index alive = starts.cols();
    for (Index j = 0; j < alive; ++j)
      for (Index i = 0; i < S; ++i) x_(i, j) = to_scalar(starts(i, j));
    const bool want_variance = config_.sample_predictions || std::isfinite(config_.max_variance) || optimism > 0;
    const bool want_reward = learned_reward_;
    ImaginedStepRule rule;
    rule.learned_reward = want_reward;
    rule.gate = std::isfinite(config_.max_variance);
    rule.max_variance = config_.max_variance;
    rule.project = config_.project;
    rule.sampler = config_.sample_predictions ? &rng : nullptr;
    rule.optimism = optimism;
    rule.optimism_cap = config_.optimism_cap;
    for (int t = 0; t < horizon && alive > 0; ++t) {
      // Act: π(x) + noise, clipped, rounded to the stored precision.
      actor(x_.leftCols(alive), a_.leftCols(alive));
      for (Index j = 0; j < alive; ++j)
        for (Index i = 0; i < A; ++i) {
          double a = a_(i, j);
          if (sigma_[i] > 0) a += sigma_[i] * rng.normal();
          a_(i, j) = to_scalar(std::min(std::max(a, low_[i]), high_[i]));
        }
      // Predict.
      model.predict(x_.leftCols(alive), a_.leftCols(alive), next_.leftCols(alive),
                    next_var_.leftCols(want_variance ? alive : 0), reward_.leftCols(want_reward ? alive : 0),
                    reward_var_.leftCols(want_reward && want_variance ? alive : 0));
      // Finish each branch's transition (imagined_step.hpp), store it, and compact the
      // surviving branches.
      Index kept = 0;
      for (Index j = 0; j < alive; ++j) {
        const ImaginedStatus status =
            imagine_step<Env, Scalar>(rule, x_.col(j), a_.col(j), next_.col(j), want_variance ? next_var_[j] : 0.0,
                                      want_reward ? reward_[j] : 0.0,
                                      want_reward && want_variance ? reward_var_[j] : 0.0, step_);
        if (!stats.count(status)) continue;
        const bool terminal = status == ImaginedStatus::kTerminal;
        out.add(step_.s, step_.a, step_.reward, step_.s_next, terminal);
        if (terminal) continue;
        for (Index i = 0; i < S; ++i) x_(i, kept) = step_.s_next[i];
        ++kept;
      }
      alive = kept;
    }
    return stats;
  }

 private:
  /// v as the replay buffer stores it, a rounding the compiler cannot drop (core/fp.hpp).
  static double to_scalar(double v) { return stored_value<Scalar>(v); }

  ImaginaryRolloutConfig config_;
  Index max_branches_;
  bool learned_reward_;
  Eigen::VectorXd low_, high_, sigma_;
  Eigen::MatrixXd x_, a_, next_;
  Eigen::RowVectorXd next_var_, reward_, reward_var_;
  ImaginedTransition<Env> step_;
};

}  // namespace pggpm::rl::model
