// SPDX-License-Identifier: MIT
#pragma once
// The training loop shared by every algorithm: paper Algorithm 2 (PGGPM), which with the
// GP model switched off (Algorithm::kDDPG) is plain DDPG — same loop, same streams, same
// warm-up, noise, minibatches and evaluation, so a comparison is fair by construction.
// One training episode per run_episode(); the numbers are Algorithm 2's lines:
//
//    1–2  networks θ^Q, θ^π and targets                  (DDPG, init stream)
//    3    R ← ∅, R_gp ← ∅                                 (R here, R_gp in the augmentation)
//    4    M ← ∅, B ← ∅                                    (both in the augmentation)
//    5    for each run_episode():
//    6      noise.reset()
//    7      s ← env.reset(seed_e)                          seeds from the reset stream
//    8      repeat until terminated or truncated:
//    9        a ← uniform(low, high)                       the first warmup_steps steps
//               | clip(π(s) + N_t, low, high)              afterwards
//   10        (s', r, terminated, truncated) ← env.step(a)
//   11        R ← R ∪ {(s, a, r, s', terminated)}          truncation is not stored: it does
//             B ← B ∪ {(s, a, r, s')}                      not gate the bootstrap
//   12–16     every rollout_interval steps, once M ≠ ∅ and learning has started (no
//             agent update would read them before): k-step rollouts of M from
//             rollout_batch states of R, acting with π + noise, into R_gp
//   17–22     if steps ≥ warmup_steps: U times             U = updates.with_model
//               minibatch ← R and R_gp (fraction f)          .per_real_step once M ≠ ∅,
//               agent.update(minibatch)                      else updates.without_model's
//               (learning rates × learning_rate_scale(updates): 1 unless a decay is set)
//               (value expansion on, M ≠ ∅: toward the targets expanded through M,
//               rl/model/value_expansion.hpp)
//             s ← s'
//   23–26   if |B| ≥ model_buffer_size: M ← fit(B), B ← ∅  (rebuild or incremental)
//           planning (once the warm-up is over, and       P = updates.with_model
//             within planning_until_steps if set):          .planning_after_episode once
//             P agent updates on minibatches as in 17–22,   M ≠ ∅, else without_model's
//             with fresh rollouts (M ≠ ∅)
//           evaluate the deterministic policy on the fixed evaluation starts
//
// Evaluation starts are reset(evaluation.seed_base + i), i < evaluation.episodes; training
// resets use seeds below 2³¹ and seed_base ≥ 2³¹, so the two sets are disjoint.
//
// Randomness: one run seed; child streams Pcg64(seed, {k}) for network initialisation
// (k = 0), exploration (1: warm-up actions and noise), minibatch sampling (2), the
// training resets (3) and the model part (4: rollout starts and noise, fit order). Same
// seed → same run, bit for bit. save()/load() between episodes restore the run exactly
// (agent, optimisers, replay, noise, every RNG, counters, and B, R_gp and the model).
//
// Env: any type that meets the environment contract (envs/environment.hpp, asserted by
// envs::check_environment<Env>()); the model part uses its optional hooks where they
// exist (the known reward, the observation projection, the terminal predicate: the same
// header and rl/model/imagined_step.hpp).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/gp/transition_reward_gp.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/io/fields.hpp"
#include "pggpm/io/rng_record.hpp"
#include "pggpm/rl/config_limits.hpp"
#include "pggpm/rl/ddpg.hpp"
#include "pggpm/rl/ddpg_actor.hpp"
#include "pggpm/rl/model/augmentation.hpp"
#include "pggpm/rl/model/concepts.hpp"
#include "pggpm/rl/model/gp_rollout_model.hpp"
#include "pggpm/rl/noise.hpp"
#include "pggpm/rl/replay_buffer.hpp"
#include "pggpm/rl/training_config.hpp"

namespace pggpm::rl {

struct EvaluationResult {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double stddev = std::numeric_limits<double>::quiet_NaN();  ///< population (numpy's np.std)
  std::vector<double> returns;
};

struct EpisodeRecord {
  std::uint64_t episode = 0;    ///< 1-based
  std::uint64_t env_steps = 0;  ///< cumulative real environment steps
  double train_return = 0;
  EvaluationResult evaluation;
  double critic_loss = std::numeric_limits<double>::quiet_NaN();  ///< mean over this episode's updates
  double actor_loss = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t updates = 0;  ///< cumulative agent updates
  // The model part (zero / NaN for DDPG).
  std::uint64_t imaginary_samples = 0;    ///< cumulative imagined transitions stored in R_gp
  std::uint64_t imagined_terminated = 0;  ///< cumulative rollout branches ended by a terminal observation
  std::uint64_t expanded_batches = 0;     ///< cumulative minibatches with value-expanded critic targets
  std::uint64_t model_fits = 0;           ///< cumulative fits of M
  std::int64_t transition_basis = 0;      ///< transition GP basis size after the episode
  std::int64_t reward_basis = 0;          ///< reward GP basis size
  /// Model one-step error on real transitions it had not seen (B before its last fit):
  /// mean squared error per observation entry and of the reward.
  double model_observation_mse = std::numeric_limits<double>::quiet_NaN();
  double model_reward_mse = std::numeric_limits<double>::quiet_NaN();
};

/// Return of one episode of the agent's deterministic policy in `env`, from its current
/// state `start` (what the last reset or set_state gave).
template <class Env, class Agent>
double policy_return(Env& env, Agent& agent, typename Env::Observation start) {
  typename Env::Action a;
  double total = 0;
  for (;;) {
    agent.act(start, a);
    const auto step = env.step(a);
    total += step.reward;
    start = step.observation;
    if (step.terminated || step.truncated) return total;
  }
}

/// Env: the environment (the contract of envs/environment.hpp). Scalar: the agent's and the replay buffers'
/// precision. Model: the model of the model part, a fittable model (rl/model/concepts.hpp);
/// by default the paper's GP model, built from LoopConfig::model.
template <class Env, class Scalar = float, class Model = model::GPRolloutModel<Env::kObservationDim, Env::kActionDim>>
class TrainingLoop {
 public:
  static constexpr int S = Env::kObservationDim;
  static constexpr int A = Env::kActionDim;
  using Agent = DDPG<Scalar>;
  using ModelType = Model;
  using Augmentation = model::ModelAugmentation<Env, Model, Scalar>;
  static_assert(model::is_fittable_model_v<Model>, "Model must be a fittable model (rl/model/concepts.hpp)");

  /// Plain DDPG (the model part off).
  TrainingLoop(Env train_env, Env eval_env, const DDPGConfig& agent_config, const TrainingConfig& config,
               std::uint64_t seed)
      : TrainingLoop(std::move(train_env), std::move(eval_env), ddpg_config(agent_config, config), seed) {}

  /// The model (for kPGGPM) is built from config.model: Model must be constructible from
  /// (const gp::TransitionRewardGPConfig&, Eigen::Index max_batch), as GPRolloutModel is.
  TrainingLoop(Env train_env, Env eval_env, const LoopConfig& config, std::uint64_t seed)
      : TrainingLoop(std::move(train_env), std::move(eval_env), config, seed, default_model(config)) {}

  /// With a model of the caller's (moved in; used by kPGGPM, ignored by kDDPG). Its
  /// predict() is asked for at most config.augmentation.rollout_batch columns.
  TrainingLoop(Env train_env, Env eval_env, const LoopConfig& config, std::uint64_t seed, Model model)
      : TrainingLoop(std::move(train_env), std::move(eval_env), config, seed, std::optional<Model>(std::move(model))) {}

  TrainingLoop(const TrainingLoop&) = delete;  // actor_ points at agent_
  TrainingLoop& operator=(const TrainingLoop&) = delete;

  const LoopConfig& loop_config() const { return loop_config_; }
  const TrainingConfig& config() const { return config_; }
  Algorithm algorithm() const { return loop_config_.algorithm; }
  Agent& agent() { return agent_; }
  const ReplayBuffer<Scalar>& replay() const { return replay_; }
  /// The model part (null for DDPG).
  const Augmentation* augmentation() const { return augmentation_ ? &*augmentation_ : nullptr; }
  /// The model M (null for DDPG): `loop.model()->transition()` is the transition GP of
  /// the default model.
  const Model* model() const { return augmentation_ ? &augmentation_->model() : nullptr; }
  std::uint64_t episodes() const { return episodes_; }
  std::uint64_t env_steps() const { return env_steps_; }

  /// One training episode (Algorithm 2, lines 6–26), then (if evaluation.episodes > 0 and one
  /// is due: evaluation_due) an evaluation.
  EpisodeRecord run_episode();

  /// Whether the episode that began after `steps_before` real steps ends with an
  /// evaluation (TrainingConfig::evaluation.interval_steps).
  bool evaluation_due(std::uint64_t steps_before) const {
    if (config_.evaluation.interval_steps <= 0) return true;
    const auto n = static_cast<std::uint64_t>(config_.evaluation.interval_steps);
    return steps_before / n != env_steps_ / n;
  }

  /// Returns of the deterministic policy from the fixed evaluation starts.
  EvaluationResult evaluate();

  static constexpr char kTag[5] = "TRLP";
  static constexpr std::uint32_t kVersion = 2;

  /// The whole run state between episodes (with the model part, if on).
  std::string save() const;

  /// Restores save()'s record into a loop built with the same configuration and seed.
  void load(std::string_view record);

  /// The record's fields (io/fields.hpp): the loop's (const) parts when writing, fresh
  /// ones when reading (the model part, if on, is read in place, last).
  template <class Io, class U, class Rng, class AgentT, class Replay, class Gauss, class OU, class Aug>
  static void fields(Io& io, const TrainingLoop& self, U& episodes, U& steps, Rng& init, Rng& explore, Rng& sample,
                     Rng& reset, AgentT& agent, Replay& replay, Gauss& gaussian, OU& ou, Aug& augmentation) {
    std::uint64_t seed = self.seed_;
    io.pod(seed);
    PGGPM_FIELD_ENSURE(io, seed == self.seed_, "training run: stored run has seed %llu, this one %llu",
                       static_cast<unsigned long long>(seed), static_cast<unsigned long long>(self.seed_));
    auto algorithm = static_cast<std::uint8_t>(self.loop_config_.algorithm);
    io.pod(algorithm);
    PGGPM_FIELD_ENSURE(io, algorithm == static_cast<std::uint8_t>(self.loop_config_.algorithm),
                       "training run: stored run is %s, this loop runs %s",
                       algorithm <= 1 ? algorithm_name(static_cast<Algorithm>(algorithm)) : "an unknown algorithm",
                       algorithm_name(self.loop_config_.algorithm));
    io.pod(episodes, steps);
    io.rng(init, explore, sample, reset);
    io.record(agent);
    // R: a flag, then its record when it is not empty.
    io.optional_record(replay);
    io.record(gaussian, ou);
    if (augmentation) io.last_record(*augmentation);
  }

 private:
  using Observation = typename Env::Observation;
  using Action = typename Env::Action;

  TrainingLoop(Env train_env, Env eval_env, const LoopConfig& config, std::uint64_t seed, std::optional<Model> model);

  static std::optional<Model> default_model(const LoopConfig& config) {
    if constexpr (std::is_constructible_v<Model, const gp::TransitionRewardGPConfig&, Eigen::Index>) {
      if (config.algorithm != Algorithm::kPGGPM) return std::nullopt;
      return Model(config.model, std::max<Eigen::Index>(config.augmentation.rollout_batch, 1));
    } else {
      static_assert(std::is_constructible_v<Model, const gp::TransitionRewardGPConfig&, Eigen::Index>,
                    "this Model cannot be built from LoopConfig::model: pass one to the constructor");
      return std::nullopt;
    }
  }

  static LoopConfig ddpg_config(const DDPGConfig& agent, const TrainingConfig& training) {
    LoopConfig c;
    c.algorithm = Algorithm::kDDPG;
    c.agent = agent;
    c.training = training;
    return c;
  }

  static Eigen::VectorXd noise_scale(const Env& env, double sigma) {
    const Eigen::VectorXd half = (env.action_high() - env.action_low()) / 2;
    return sigma * half;
  }

  bool has_model() const { return augmentation_ && augmentation_->has_model(); }
  bool learning() const { return env_steps_ > static_cast<std::uint64_t>(config_.warmup_steps); }

  struct UpdateLosses {
    double critic = 0, actor = 0;
    std::uint64_t updates = 0, actor_updates = 0;  // actor: over the updates that stepped it
  };

  /// Algorithm 2 lines 17–22: one minibatch, one agent update.
  void update_agent(UpdateLosses& losses);

  /// Planning between episodes (UpdateSchedule::planning_after_episode of the schedule in
  /// force), once the warm-up is over (so also right after a warm-up that ends with the
  /// episode, when the first model has just been fitted: the policy improves before the
  /// next real episode); with a model, a fresh rollout batch before every
  /// rollout_interval × updates.with_model.per_real_step updates.
  void plan(UpdateLosses& losses);

  /// Warm-up: uniform in [low, high]. Afterwards: clip(π(s) + N_t, low, high).
  void select_action(const Observation& s, Action& a);

  /// Line 17: R alone for DDPG; R and R_gp (imaginary_fraction from R_gp once it holds
  /// samples) for PGGPM.
  void sample_minibatch(ReplayBatch<Scalar>& out);

  LoopConfig loop_config_;
  TrainingConfig config_;
  std::uint64_t seed_;
  Env train_env_, eval_env_;
  Pcg64 init_rng_, explore_rng_, sample_rng_, reset_rng_;
  Agent agent_;
  ReplayBuffer<Scalar> replay_;
  ReplayBatch<Scalar> batch_;
  Eigen::Matrix<Scalar, 1, Eigen::Dynamic> targets_;  ///< value-expanded critic targets
  GaussianNoise gaussian_;
  OrnsteinUhlenbeckNoise ou_;
  DDPGActor<Scalar> actor_;
  std::optional<Augmentation> augmentation_;
  Eigen::VectorXd low_, high_;
  Action action_;
  std::uint64_t episodes_ = 0, env_steps_ = 0;
};

// ---- The members, in the order of Algorithm 2 (declared in the class above; defined here so
// that an explicit instantiation declaration, rl/prebuilt_loops.hpp, keeps them out of
// the programs that link the compiled instantiations).

template <class Env, class Scalar, class Model>
TrainingLoop<Env, Scalar, Model>::TrainingLoop(Env train_env, Env eval_env, const LoopConfig& config,
                                               std::uint64_t seed, std::optional<Model> model)
    : loop_config_((config.validate<Env>(), config)),
      config_(config.training),
      seed_(seed),
      train_env_(std::move(train_env)),
      eval_env_(std::move(eval_env)),
      init_rng_(SeedSequence(seed, {0})),
      explore_rng_(SeedSequence(seed, {1})),
      sample_rng_(SeedSequence(seed, {2})),
      reset_rng_(SeedSequence(seed, {3})),
      agent_(S, train_env_.action_low(), train_env_.action_high(), config.agent, init_rng_),  // lines 1–2
      replay_(S, A, config.training.replay.capacity),                                         // line 3
      batch_(S, A, config.agent.batch_size),
      targets_(config.agent.batch_size),
      gaussian_(noise_scale(train_env_, config.training.exploration.sigma)),
      ou_(noise_scale(train_env_, config.training.exploration.sigma), config.training.exploration.ou_theta,
          config.training.exploration.ou_dt),
      actor_(agent_) {
  low_ = train_env_.action_low();
  high_ = train_env_.action_high();
  if (config.algorithm == Algorithm::kPGGPM) {  // lines 3–4: R_gp ← ∅, M ← ∅, B ← ∅
    PGGPM_ENSURE(model.has_value(), "TrainingLoop: PGGPM needs a model");
    augmentation_.emplace(config.augmentation, std::move(*model), low_, high_, Pcg64(SeedSequence(seed, {4})),
                          config.agent.batch_size);
  }
}

template <class Env, class Scalar, class Model>
EpisodeRecord TrainingLoop<Env, Scalar, Model>::run_episode() {
  EpisodeRecord record;
  const std::uint64_t steps_before = env_steps_;
  gaussian_.reset();  // line 6
  ou_.reset();
  const std::uint64_t reset_seed = reset_rng_.below(std::uint64_t{1} << 31);
  Observation s = train_env_.reset(reset_seed);  // line 7
  UpdateLosses losses;
  for (;;) {                                     // line 8
    select_action(s, action_);                   // line 9
    const auto step = train_env_.step(action_);  // line 10
    ++env_steps_;
    record.train_return += step.reward;
    replay_.add(s, action_, step.reward, step.observation, step.terminated);  // line 11: R
    if (augmentation_) {
      augmentation_->on_real_transition(s, action_, step.reward, step.observation);  // line 11: B
      if (learning()) augmentation_->maybe_rollout(actor_, replay_);                 // lines 12–16
    }
    if (learning()) {
      const int updates = config_.updates.schedule(has_model()).per_real_step;
      for (int u = 0; u < updates; ++u) update_agent(losses);  // lines 17–22
    }
    s = step.observation;
    if (step.terminated || step.truncated) break;
  }
  if (augmentation_) augmentation_->on_episode_end();  // lines 23–26
  plan(losses);
  ++episodes_;
  record.episode = episodes_;
  record.env_steps = env_steps_;
  if (losses.updates > 0) {
    record.critic_loss = losses.critic / static_cast<double>(losses.updates);
    if (losses.actor_updates > 0) record.actor_loss = losses.actor / static_cast<double>(losses.actor_updates);
  }
  record.updates = agent_.updates();
  if (augmentation_) {
    const model::ModelAugmentationStats& st = augmentation_->stats();
    record.imaginary_samples = st.imaginary_samples;
    record.imagined_terminated = st.terminated;
    record.expanded_batches = st.expanded_batches;
    record.model_fits = st.fits;
    record.transition_basis = static_cast<std::int64_t>(augmentation_->transition_basis_size());
    record.reward_basis = static_cast<std::int64_t>(augmentation_->reward_basis_size());
    record.model_observation_mse = st.holdout_observation_mse;
    record.model_reward_mse = st.holdout_reward_mse;
  }
  if (config_.evaluation.episodes > 0 && evaluation_due(steps_before)) record.evaluation = evaluate();
  return record;
}

template <class Env, class Scalar, class Model>
void TrainingLoop<Env, Scalar, Model>::update_agent(UpdateLosses& losses) {
  if (config_.learning_rate.enabled()) agent_.set_learning_rate_scale(config_.learning_rate.scale(agent_.updates()));
  sample_minibatch(batch_);
  DDPGUpdateStats stats;
  if (augmentation_ && augmentation_->expands_targets()) {  // value expansion
    auto y = targets_.leftCols(batch_.size());
    augmentation_->expand_targets(agent_, batch_, y);
    stats = agent_.update(batch_, y);
  } else {
    stats = agent_.update(batch_);
  }
  losses.critic += stats.critic_loss;
  if (stats.actor_updated) {
    losses.actor += stats.actor_loss;
    ++losses.actor_updates;
  }
  ++losses.updates;
}

template <class Env, class Scalar, class Model>
void TrainingLoop<Env, Scalar, Model>::plan(UpdateLosses& losses) {
  if (env_steps_ < static_cast<std::uint64_t>(config_.warmup_steps)) return;
  const Updates& u = config_.updates;
  if (u.planning_until_steps > 0 && env_steps_ > static_cast<std::uint64_t>(u.planning_until_steps)) return;
  const bool model = has_model();
  const int updates = u.schedule(model).planning_after_episode;
  const std::int64_t every = std::max<std::int64_t>(1, std::int64_t{loop_config_.augmentation.rollout_interval} *
                                                           std::max(1, u.with_model.per_real_step));
  for (int i = 0; i < updates; ++i) {
    if (model && i % every == 0) augmentation_->rollout_now(actor_, replay_);
    update_agent(losses);
  }
}

template <class Env, class Scalar, class Model>
void TrainingLoop<Env, Scalar, Model>::select_action(const Observation& s, Action& a) {
  if (env_steps_ < static_cast<std::uint64_t>(config_.warmup_steps)) {
    for (int i = 0; i < A; ++i) a[i] = explore_rng_.uniform(low_[i], high_[i]);
    return;
  }
  agent_.act(s, a);
  if (config_.exploration.noise == NoiseType::kNone) return;
  Eigen::Matrix<double, A, 1> n;
  if (config_.exploration.noise == NoiseType::kGaussian) gaussian_.sample(explore_rng_, n);
  else ou_.sample(explore_rng_, n);
  for (int i = 0; i < A; ++i) a[i] = std::min(std::max(a[i] + n[i], low_[i]), high_[i]);
}

template <class Env, class Scalar, class Model>
void TrainingLoop<Env, Scalar, Model>::sample_minibatch(ReplayBatch<Scalar>& out) {
  if (augmentation_) augmentation_->sample_minibatch(replay_, sample_rng_, out);
  else sample_mixed<Scalar>(replay_, nullptr, 0.0, sample_rng_, out);
}

template <class Env, class Scalar, class Model>
EvaluationResult TrainingLoop<Env, Scalar, Model>::evaluate() {
  EvaluationResult result;
  result.returns.reserve(config_.evaluation.episodes);
  for (int i = 0; i < config_.evaluation.episodes; ++i)
    result.returns.push_back(
        policy_return(eval_env_, agent_,
                      eval_env_.reset(config_.evaluation.seed_base + static_cast<std::uint64_t>(i))));
  if (!result.returns.empty()) {
    double sum = 0, sq = 0;
    for (double r : result.returns) sum += r;
    result.mean = sum / static_cast<double>(result.returns.size());
    for (double r : result.returns) sq += (r - result.mean) * (r - result.mean);
    result.stddev = std::sqrt(sq / static_cast<double>(result.returns.size()));
  }
  return result;
}

template <class Env, class Scalar, class Model>
std::string TrainingLoop<Env, Scalar, Model>::save() const {
  io::FieldWriter w(kTag, kVersion);
  fields(w, *this, episodes_, env_steps_, init_rng_, explore_rng_, sample_rng_, reset_rng_, agent_, replay_, gaussian_,
         ou_, augmentation_);
  return w.finish();
}

template <class Env, class Scalar, class Model>
void TrainingLoop<Env, Scalar, Model>::load(std::string_view record) {
  io::FieldReader r(record, io::RecordForm{kTag, kVersion}, "training run");
  // Every part is loaded into a fresh object first and the loop takes them only once all
  // loaded: a bad record leaves the loop as it was. The model part goes last (its own
  // load() validates everything but the model before it changes anything).
  std::uint64_t episodes = 0, steps = 0;
  Pcg64 init = init_rng_, explore = explore_rng_, sample = sample_rng_, reset = reset_rng_;
  Pcg64 scratch;  // the fresh agent's initial weights are replaced by the record's
  Agent agent(S, low_, high_, loop_config_.agent, scratch);
  ReplayBuffer<Scalar> replay(S, A, replay_.capacity());
  GaussianNoise gaussian = gaussian_;
  OrnsteinUhlenbeckNoise ou = ou_;
  fields(r, *this, episodes, steps, init, explore, sample, reset, agent, replay, gaussian, ou, augmentation_);
  agent_ = std::move(agent);
  replay_ = std::move(replay);
  gaussian_ = std::move(gaussian);
  ou_ = std::move(ou);
  episodes_ = episodes;
  env_steps_ = steps;
  init_rng_ = init;
  explore_rng_ = explore;
  sample_rng_ = sample;
  reset_rng_ = reset;
}

}  // namespace pggpm::rl

#if defined(PGGPM_PREBUILT_LOOPS)
#include "pggpm/rl/prebuilt_loops.hpp"  // the loops compiled in pggpm::prebuilt_loops
#endif
