// SPDX-License-Identifier: MIT
#pragma once
// ModelAugmentation: the model part of paper Algorithm 2 (docs/spec.md §5) as one
// component that a training loop calls at three points: it learns a model from real
// transitions and augments the agent's minibatches with transitions imagined by it. Plain
// DDPG is the same loop without it.
//
//   line 11   on_real_transition(s, a, r, s')   B ← B ∪ {(s, a, r, s')}     (R is the loop's)
//   line 12   maybe_rollout(actor, R)           every N real steps, once M ≠ ∅:
//   line 13                                       sample N start states from R
//   line 14–15                                    k-step rollouts of M into R_gp
//   line 17   sample_minibatch(R, rng, batch)   round(f·n) from R_gp, the rest from R
//   line 23   on_episode_end()                  if |B| ≥ model_buffer_size:
//   line 24                                       M ← fit(B)   (rebuild or incremental)
//   line 25                                       B ← ∅
//
// Fitting. kRebuild is Algorithm 1 as printed: M is reset and refitted from B alone, in
// random order. kIncremental is the abstract's "incremental way": one model for the whole
// run, B's transitions added to it in random order. Before each fit the model's one-step
// error on B (transitions it has not seen yet) is recorded: a held-out error for free.
//
// Randomness: one stream owned by the component (start states, rollout noise, sampled
// predictions, fit order), given at construction; save()/load() restore it with
// everything else (B, R_gp, the model, counters), so a run resumes bit for bit.
//
// The model is a fittable model (concepts.hpp); GPRolloutModel (gp_rollout_model.hpp) is
// the paper's GP model in that form.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/io/fields.hpp"
#include "pggpm/io/rng_record.hpp"
#include "pggpm/rl/config_limits.hpp"
#include "pggpm/rl/model/concepts.hpp"
#include "pggpm/rl/model/imaginary_rollout.hpp"
#include "pggpm/rl/model/value_expansion.hpp"
#include "pggpm/rl/replay_buffer.hpp"

namespace pggpm::rl::model {

enum class ModelFitMode : std::uint8_t {
  kIncremental = 0,  ///< one model for the whole run, grown by every fit (the abstract)
  kRebuild = 1,      ///< M ← fit(B) from scratch at every fit (Algorithm 1 as printed)
};

/// Algorithm 2's model settings: everything the paper leaves open. Each default's
/// measurement and its command: docs/measurements.md §2; departures from the paper:
/// docs/deviations.md.
struct ModelAugmentationConfig {
  /// |B|: real transitions collected before each fit (200: one Pendulum episode).
  std::int64_t model_buffer_size = 200;
  /// Fit at the end of the episode in which B became full (Algorithm 2 line 23); false:
  /// fit at the real step that fills B.
  bool fit_at_episode_end = true;
  /// Grow one model over the run, or rebuild it from B at every fit.
  ModelFitMode fit_mode = ModelFitMode::kIncremental;
  /// N: real steps between rollout batches (the paper: the minibatch size).
  int rollout_interval = 1;
  /// Start states per rollout batch (the paper: N, the minibatch size).
  int rollout_batch = 64;
  /// Branch from s' (the next observation of a sampled real transition) instead of s.
  bool start_from_next = false;
  /// round(fraction · batch) of every minibatch comes from R_gp once it is non-empty.
  double imaginary_fraction = 0.8;
  /// R_gp's capacity (a ring: the oldest imagined transitions are overwritten first).
  std::int64_t imaginary_capacity = 100000;
  /// The reward of every imagined transition, in the rollouts (docs/spec.md §5.2) and in
  /// value expansion (§5.4): the environment's known reward, the model's learned one (the
  /// paper's reward GP: docs/deviations.md), or kAuto, the known one where the
  /// environment has it (Pendulum-v1, MountainCarContinuous) and the learned one
  /// elsewhere. The presets say which they use (rl/presets.hpp).
  RewardSource reward_source = RewardSource::kAuto;
  /// k, sampling, variance bound, projection and rollout noise.
  ImaginaryRolloutConfig rollout;
  /// The critic's targets expanded through the model (value_expansion.hpp); its reward
  /// and projection are the rollouts' (reward_source, rollout.project). horizon 0: off.
  ValueExpansionConfig value_expansion;

  /// Every field on its own (the bounds: rl/config_limits.hpp).
  void validate() const {
    PGGPM_ENSURE(model_buffer_size >= 1 && model_buffer_size <= ConfigLimits::kMaxModelBufferSize,
                 "ModelAugmentationConfig.model_buffer_size must be in [1, %lld] (got %lld)",
                 static_cast<long long>(ConfigLimits::kMaxModelBufferSize), static_cast<long long>(model_buffer_size));
    PGGPM_ENSURE(static_cast<unsigned>(fit_mode) <= 1, "ModelAugmentationConfig.fit_mode: unknown value");
    PGGPM_ENSURE(rollout_interval >= 1, "ModelAugmentationConfig.rollout_interval must be >= 1 (got %d)",
                 rollout_interval);
    PGGPM_ENSURE(rollout_batch >= 1 && rollout_batch <= ConfigLimits::kMaxRolloutBatch,
                 "ModelAugmentationConfig.rollout_batch must be >= 1 and at most %d (got %d)",
                 ConfigLimits::kMaxRolloutBatch, rollout_batch);
    PGGPM_ENSURE(imaginary_fraction >= 0 && imaginary_fraction <= 1,
                 "ModelAugmentationConfig.imaginary_fraction must be in [0, 1] (got %g)", imaginary_fraction);
    PGGPM_ENSURE(imaginary_capacity >= 1 && imaginary_capacity <= ConfigLimits::kMaxReplayCapacity,
                 "ModelAugmentationConfig.imaginary_capacity must be >= 1 and at most %lld (got %lld)",
                 static_cast<long long>(ConfigLimits::kMaxReplayCapacity), static_cast<long long>(imaginary_capacity));
    PGGPM_ENSURE(static_cast<unsigned>(reward_source) <= 2, "ModelAugmentationConfig.reward_source: unknown value");
    rollout.validate();
    value_expansion.validate();
  }

  /// validate(), and what environment Env allows: a known reward source needs a known
  /// reward of Env (learns_reward, imagined_step.hpp).
  template <class Env>
  void validate() const {
    validate();
    (void)learns_reward<Env>(reward_source);
  }
};

/// Counters since construction.
struct ModelAugmentationStats {
  std::uint64_t real_transitions = 0;   ///< seen by on_real_transition()
  std::uint64_t fits = 0;               ///< model fits
  std::uint64_t rollout_batches = 0;    ///< maybe_rollout() calls that rolled out
  std::uint64_t imaginary_samples = 0;  ///< imagined transitions stored in R_gp
  std::uint64_t stopped_variance = 0;   ///< branches stopped by the variance bound
  std::uint64_t stopped_invalid = 0;    ///< branches stopped by a non-finite prediction
  std::uint64_t terminated = 0;         ///< branches ended by a terminal observation
  /// Value expansion (value_expansion.hpp): the expand_targets() calls, and the imagined
  /// steps of their branches summed over them.
  std::uint64_t expanded_batches = 0;
  ImaginedStats expansion;
  /// One-step error of the model on B just before the last fit (mean squared error per
  /// observation dimension, and of the reward); NaN before the first fit on a model.
  double holdout_observation_mse = std::numeric_limits<double>::quiet_NaN();
  double holdout_reward_mse = std::numeric_limits<double>::quiet_NaN();
};

template <class Env, class Model, class Scalar = float>
class ModelAugmentation {
 public:
  static constexpr int S = Env::kObservationDim;
  static constexpr int A = Env::kActionDim;
  using Index = Eigen::Index;
  static_assert(is_fittable_model_v<Model>, "Model must be a fittable model (rl/model/concepts.hpp)");

  /// `model` is moved in (its initial state is the empty model M = ∅ unless it already
  /// holds samples); `rng` is this component's stream; `agent_batch` is the largest
  /// minibatch expand_targets() is given (needed only with value expansion on).
  ModelAugmentation(const ModelAugmentationConfig& config, Model model, const Eigen::VectorXd& action_low,
                    const Eigen::VectorXd& action_high, Pcg64 rng, Index agent_batch = 0)
      : config_((config.validate(), config)),
        model_(std::move(model)),
        rollout_(config.rollout, action_low, action_high, config.rollout_batch, config.reward_source),
        buffer_(S, A, buffer_capacity(config)),
        imaginary_(S, A, config.imaginary_capacity),
        rng_(rng),
        starts_(S, config.rollout_batch),
        start_batch_(S, A, config.rollout_batch),
        predicted_(S, buffer_capacity(config)),
        predicted_reward_(buffer_capacity(config)),
        held_obs_(S, buffer_capacity(config)),
        held_act_(A, buffer_capacity(config)),
        order_(static_cast<std::size_t>(buffer_capacity(config))) {
    if (config.value_expansion.enabled()) {
      PGGPM_ENSURE(agent_batch >= 1, "ModelAugmentation: value expansion needs the agent's batch size");
      expansion_.emplace(config.value_expansion, config.reward_source, config.rollout.project, action_low, action_high,
                         agent_batch, config.rollout_batch);
    }
  }

  const ModelAugmentationConfig& config() const { return config_; }
  const Model& model() const { return model_; }
  Model& model() { return model_; }
  /// B (double precision: the model learns from exactly what the environment returned).
  const ReplayBuffer<double>& model_buffer() const { return buffer_; }
  /// R_gp.
  const ReplayBuffer<Scalar>& imaginary_replay() const { return imaginary_; }
  const ModelAugmentationStats& stats() const { return stats_; }
  bool has_model() const { return !model_.empty(); }
  Index transition_basis_size() const { return model_.transition_basis_size(); }
  Index reward_basis_size() const { return model_.reward_basis_size(); }

  /// Algorithm 2 line 11 (the B part): stores a real transition in B. With
  /// fit_at_episode_end = false, fits when B becomes full and returns true.
  template <class DS, class DA, class DN>
  bool on_real_transition(const Eigen::MatrixBase<DS>& s, const Eigen::MatrixBase<DA>& a, double r,
                          const Eigen::MatrixBase<DN>& s_next) {
    buffer_.add(s, a, r, s_next, false);
    ++stats_.real_transitions;
    ++steps_since_rollout_;
    if (!config_.fit_at_episode_end && buffer_.size() >= config_.model_buffer_size) {
      fit();
      return true;
    }
    return false;
  }

  /// Algorithm 2 lines 12–16: every rollout_interval real steps (counted by
  /// on_real_transition), once a model exists and R is not empty, rolls the model out
  /// from rollout_batch start states drawn from R (uniformly, with replacement) into R_gp.
  /// Returns the number of imagined transitions stored (0 when it did not roll out).
  template <class Actor>
  std::uint64_t maybe_rollout(Actor&& actor, const ReplayBuffer<Scalar>& real) {
    if (steps_since_rollout_ < config_.rollout_interval) return 0;
    if (model_.empty() || real.empty()) return 0;
    steps_since_rollout_ = 0;
    return rollout_now(std::forward<Actor>(actor), real);
  }

  /// One rollout batch regardless of the step counter (needs a model and a non-empty R).
  template <class Actor>
  std::uint64_t rollout_now(Actor&& actor, const ReplayBuffer<Scalar>& real) {
    PGGPM_ENSURE(!model_.empty(), "ModelAugmentation::rollout_now: there is no model yet");
    PGGPM_ENSURE(real.observation_dim() == S && real.action_dim() == A,
                 "ModelAugmentation: the real replay holds %lld/%lld-dimensional transitions, the environment %d/%d",
                 static_cast<long long>(real.observation_dim()), static_cast<long long>(real.action_dim()), S, A);
    real.sample(rng_, start_batch_);
    if (config_.start_from_next) starts_ = start_batch_.next_observations.template cast<double>();
    else starts_ = start_batch_.observations.template cast<double>();
    const RolloutStats r =
        rollout_.run(starts_, std::forward<Actor>(actor), model_, rng_, imaginary_, horizon(), optimism());
    ++stats_.rollout_batches;
    stats_.imaginary_samples += r.transitions;
    stats_.stopped_variance += r.stopped_variance;
    stats_.stopped_invalid += r.stopped_invalid;
    stats_.terminated += r.terminated;
    return r.transitions;
  }

  /// Whether the critic's targets are expanded through the model now (value expansion on
  /// and a model fitted).
  bool expands_targets() const { return expansion_.has_value() && !model_.empty(); }

  /// The value-expanded critic targets of `batch` into `targets` (1×n), using `agent`'s
  /// target actor and target value (value_expansion.hpp). Needs expands_targets().
  template <class Agent>
  ValueExpansionStats expand_targets(Agent& agent, const ReplayBatch<Scalar>& batch,
                                     Eigen::Ref<Eigen::Matrix<Scalar, 1, Eigen::Dynamic>> targets) {
    PGGPM_ENSURE(expands_targets(), "ModelAugmentation::expand_targets: value expansion is off or there is no model");
    const ValueExpansionStats s = expansion_->targets(agent, model_, batch, targets);
    ++stats_.expanded_batches;
    stats_.expansion += s;
    return s;
  }

  /// k of the next rollout batch: rollout.horizon, or with a schedule (max_horizon >
  /// horizon) rounded linear growth from horizon after the first fit to max_horizon
  /// horizon_schedule_fits fits later.
  int horizon() const {
    const ImaginaryRolloutConfig& c = config_.rollout;
    if (c.max_horizon <= c.horizon || stats_.fits <= 1) return c.horizon;
    const double progress =
        std::min(1.0, static_cast<double>(stats_.fits - 1) / static_cast<double>(c.horizon_schedule_fits));
    return c.horizon + static_cast<int>(std::lround(progress * (c.max_horizon - c.horizon)));
  }

  /// β of the next rollout batch (docs/spec.md §5.7): rollout.optimism, or with a half-life
  /// h > 0 rollout.optimism · 2^(−n/h) after n real transitions.
  double optimism() const {
    const ImaginaryRolloutConfig& c = config_.rollout;
    if (c.optimism_half_life <= 0) return c.optimism;
    return c.optimism * std::exp2(-static_cast<double>(stats_.real_transitions) / c.optimism_half_life);
  }

  /// Algorithm 2 line 17: a minibatch from R and R_gp (R alone while R_gp is empty).
  void sample_minibatch(const ReplayBuffer<Scalar>& real, Pcg64& rng, ReplayBatch<Scalar>& out) const {
    sample_mixed<Scalar>(real, &imaginary_, config_.imaginary_fraction, rng, out);
  }

  /// Algorithm 2 lines 23–26: fits when B is full (fit_at_episode_end). Returns whether
  /// it fitted.
  bool on_episode_end() {
    if (config_.fit_at_episode_end && buffer_.size() >= config_.model_buffer_size) {
      fit();
      return true;
    }
    return false;
  }

  /// M ← fit(B) (kRebuild: from scratch; kIncremental: added to M), B ← ∅. Records the
  /// held-out one-step error of the model on B first (when a model exists).
  void fit() {
    const Index n = buffer_.size();
    if (n == 0) return;
    record_holdout_error(n);
    if (config_.fit_mode == ModelFitMode::kRebuild) model_.reset();
    // Algorithm 1 over B in random order: Fisher–Yates with this component's stream.
    for (Index i = 0; i < n; ++i) order_[static_cast<std::size_t>(i)] = i;
    for (Index i = n - 1; i > 0; --i) {
      const auto j = static_cast<Index>(rng_.below(static_cast<std::uint64_t>(i + 1)));
      std::swap(order_[static_cast<std::size_t>(i)], order_[static_cast<std::size_t>(j)]);
    }
    for (Index i = 0; i < n; ++i) {
      const Index k = order_[static_cast<std::size_t>(i)];
      model_.add(buffer_.observation(k), buffer_.action(k), buffer_.reward(k), buffer_.next_observation(k));
    }
    if constexpr (has_relearn_v<Model>) model_.relearn_if_due();  // hyper-parameters, if due
    buffer_.clear();
    ++stats_.fits;
  }

  /// The record: "MAUG" v3 (the model augmentation). Version 3 adds the counts of terminal
  /// branches and of value expansion to the counters; load() still reads version 2 and its
  /// earlier name "GPAC" v1 (the same payload as v2), whose missing counts start at zero.
  static constexpr char kTag[5] = "MAUG";
  static constexpr std::uint32_t kVersion = 3;
  static constexpr io::RecordForm kPreviousForm{"MAUG", 2};
  static constexpr io::RecordForm kOldForm{"GPAC", 1};

  /// The whole state: configuration fingerprint, counters, the stream, B, R_gp, the model.
  std::string save() const {
    io::FieldWriter w(kTag, kVersion);
    fields(w, config_, steps_since_rollout_, stats_, rng_, buffer_, imaginary_, model_);
    return w.finish();
  }

  /// Restores save()'s record (or a "MAUG" v2 or "GPAC" v1 one) into a component built
  /// with the same configuration. Every part is validated before this component changes;
  /// only the model's own load() runs in place (last), so a record whose model part is bad
  /// leaves the model as that load() leaves it and everything else unchanged.
  void load(std::string_view record) {
    io::FieldReader r(record, io::RecordForm{kTag, kVersion}, {kPreviousForm, kOldForm}, "model augmentation");
    std::int64_t since = 0;
    ModelAugmentationStats st;
    Pcg64 rng = rng_;
    ReplayBuffer<double> buffer(S, A, buffer_.capacity());
    ReplayBuffer<Scalar> imaginary(S, A, imaginary_.capacity());
    fields(r, config_, since, st, rng, buffer, imaginary, model_);
    buffer_ = std::move(buffer);
    imaginary_ = std::move(imaginary);
    rng_ = rng;
    stats_ = st;
    steps_since_rollout_ = since;
  }

  /// The record's fields (io/fields.hpp): this component's (const) parts when writing, the
  /// fresh parts to read into (and the model, read in place, last) when reading.
  template <class Io, class Since, class Stats, class Rng, class Buffer, class Imaginary, class M>
  static void fields(Io& io, const ModelAugmentationConfig& config, Since& since, Stats& st, Rng& rng, Buffer& buffer,
                     Imaginary& imaginary, M& model) {
    io.template same<std::int64_t>(
        "model augmentation: stored |B|/rollout_batch/imaginary_capacity %lld/%lld/%lld differ from this "
        "configuration's %lld/%lld/%lld",
        config.model_buffer_size, config.rollout_batch, config.imaginary_capacity);
    io.pod(io::stored_as<std::int64_t>(since));
    PGGPM_FIELD_ENSURE(io, since >= 0, "model augmentation: corrupt step counter");
    io.pod(st.real_transitions, st.fits, st.rollout_batches, st.imaginary_samples, st.stopped_variance,
           st.stopped_invalid, st.holdout_observation_mse, st.holdout_reward_mse);
    if (io.version() >= 3) {
      io.pod(st.terminated, st.expanded_batches, st.expansion.transitions, st.expansion.stopped_variance,
             st.expansion.stopped_invalid, st.expansion.terminated);
    }
    io.rng(rng);
    // B and R_gp: a flag each, then the buffer's record when it is not empty.
    io.optional_record(buffer);
    io.optional_record(imaginary);
    io.last_record(model);
  }

 private:
  /// B holds up to one episode more than |B| when fitting waits for the episode's end.
  static Index buffer_capacity(const ModelAugmentationConfig& c) {
    const Index extra = c.fit_at_episode_end ? std::max<Index>(Env::kMaxEpisodeSteps, 1) : 0;
    return static_cast<Index>(c.model_buffer_size) + extra;
  }

  void record_holdout_error(Index n) {
    if (model_.empty()) return;
    const auto obs = buffer_observations(n);
    // In chunks of rollout_batch: the model is only ever asked for that many columns.
    const Index chunk = config_.rollout_batch;
    for (Index b = 0; b < n; b += chunk) {
      const Index m = std::min(chunk, n - b);
      model_.predict(obs.first.middleCols(b, m), obs.second.middleCols(b, m), predicted_.middleCols(b, m),
                     predicted_reward_.leftCols(0), predicted_reward_.middleCols(b, m), predicted_reward_.leftCols(0));
    }
    double se = 0, re = 0;
    for (Index i = 0; i < n; ++i) {
      se += (predicted_.col(i) - buffer_.next_observation(i)).squaredNorm();
      const double d = predicted_reward_[i] - buffer_.reward(i);
      re += d * d;
    }
    stats_.holdout_observation_mse = se / static_cast<double>(n * S);
    stats_.holdout_reward_mse = re / static_cast<double>(n);
  }

  /// B's observations and actions in storage order (B is never wrapped: it is cleared at
  /// every fit and sized to hold everything until then).
  std::pair<Eigen::Ref<const Eigen::MatrixXd>, Eigen::Ref<const Eigen::MatrixXd>> buffer_observations(Index n) {
    for (Index i = 0; i < n; ++i) {
      held_obs_.col(i) = buffer_.observation(i);
      held_act_.col(i) = buffer_.action(i);
    }
    return {held_obs_.leftCols(n), held_act_.leftCols(n)};
  }

  ModelAugmentationConfig config_;
  Model model_;
  ImaginaryRollout<Env, Scalar> rollout_;
  ReplayBuffer<double> buffer_;
  ReplayBuffer<Scalar> imaginary_;
  Pcg64 rng_;
  Eigen::MatrixXd starts_;
  ReplayBatch<Scalar> start_batch_;
  Eigen::MatrixXd predicted_;
  Eigen::RowVectorXd predicted_reward_;
  Eigen::MatrixXd held_obs_, held_act_;
  std::vector<Index> order_;
  Index steps_since_rollout_ = 0;
  ModelAugmentationStats stats_;
  std::optional<ValueExpansion<Env, Scalar>> expansion_;
};

}  // namespace pggpm::rl::model
