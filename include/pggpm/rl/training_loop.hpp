#pragma once
// The training loop shared by every algorithm (paper Algorithm 2 with the GP model
// switched off is plain DDPG), one training episode per run_episode():
//
//   s ← env.reset(seed_e)                         seeds drawn from the run's RNG
//   noise.reset()
//   repeat until terminated or truncated:
//     a ← uniform(low, high)                      during the first warmup_steps steps
//       | clip(π(s) + N_t, low, high)             afterwards
//     (s', r, terminated, truncated) ← env.step(a)
//     R ← R ∪ {(s, a, r, s', terminated)}         truncation is not stored: it does
//                                                 not gate the bootstrap
//     [Algorithm 2 adds here: B ← B ∪ {...}; every N steps, k-step model rollouts from
//      states of R into R_gp; when B is full, refit the model]
//     if steps ≥ warmup_steps: updates_per_step times
//       minibatch ← sample_mixed(R, R_gp, fraction)   (R only here)
//       agent.update(minibatch)                    critic, actor, soft targets
//     s ← s'
//   evaluate the deterministic policy on the fixed evaluation starts
//
// Evaluation starts are reset(eval_seed_base + i), i < eval_episodes; training resets use
// seeds below 2³¹ and eval_seed_base ≥ 2³¹, so the two sets are disjoint.
//
// Randomness: one run seed; child streams Pcg64(seed, {k}) for network initialisation
// (k = 0), exploration (1: warm-up actions and noise), minibatch sampling (2) and the
// training resets (3). Same seed → same run, bit for bit. save()/load() between episodes
// restore the run exactly (agent, optimisers, replay, noise, every RNG, counters).
//
// Env contract: kObservationDim, kActionDim, Observation, Action, reset(optional seed),
// step(action) → {observation, reward, terminated, truncated}, action_low/high().

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/rl/ddpg.hpp"
#include "pggpm/rl/noise.hpp"
#include "pggpm/rl/replay_buffer.hpp"

namespace pggpm::rl {

enum class NoiseType : std::uint8_t { kGaussian = 0, kOrnsteinUhlenbeck = 1, kNone = 2 };

/// Training-loop settings. Defaults measured to make DDPG learn Pendulum-v1 in ≤ 30
/// episodes (issue 4's closing note); sources per field.
struct TrainingConfig {
  /// Uniform-random steps before learning starts. 200 = one episode: SB3's DDPG default
  /// is 100, the comparison in issue 4 used 200; rl-zoo's 10 000 would spend 50 of 100
  /// episodes on warm-up (facts.md §3.7).
  int warmup_steps = 200;
  int updates_per_step = 1;                ///< SB3 train_freq 1, gradient_steps 1; cleanrl.
  NoiseType noise = NoiseType::kGaussian;  ///< TD3 / SB3 / cleanrl / rl-zoo Pendulum.
  /// Noise σ as a fraction of the action half-range: 0.1 (rl-zoo Pendulum, cleanrl); the
  /// DDPG paper's OU noise used 0.2.
  double noise_sigma = 0.1;
  double ou_theta = 0.15;                 ///< DDPG paper.
  double ou_dt = 1e-2;                    ///< OpenAI baselines / SB3.
  std::int64_t replay_capacity = 200000;  ///< rl-zoo Pendulum.
  int eval_episodes = 20;                 ///< fixed evaluation starts per evaluation.
  std::uint64_t eval_seed_base = std::uint64_t{1} << 31;  ///< first evaluation seed.

  void validate() const {
    PGGPM_ENSURE(warmup_steps >= 0, "TrainingConfig.warmup_steps must be >= 0 (got %d)", warmup_steps);
    PGGPM_ENSURE(updates_per_step >= 0, "TrainingConfig.updates_per_step must be >= 0 (got %d)", updates_per_step);
    PGGPM_ENSURE(noise_sigma >= 0 && std::isfinite(noise_sigma), "TrainingConfig.noise_sigma must be >= 0 (got %g)",
                 noise_sigma);
    PGGPM_ENSURE(ou_theta >= 0 && std::isfinite(ou_theta), "TrainingConfig.ou_theta must be >= 0 (got %g)", ou_theta);
    PGGPM_ENSURE(ou_dt > 0 && std::isfinite(ou_dt), "TrainingConfig.ou_dt must be positive (got %g)", ou_dt);
    PGGPM_ENSURE(replay_capacity >= 1, "TrainingConfig.replay_capacity must be at least 1");
    PGGPM_ENSURE(eval_episodes >= 0, "TrainingConfig.eval_episodes must be >= 0 (got %d)", eval_episodes);
    PGGPM_ENSURE(eval_seed_base >= (std::uint64_t{1} << 31),
                 "TrainingConfig.eval_seed_base must be >= 2^31 so evaluation starts differ from training starts");
  }
};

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
};

template <class Env, class Scalar = float>
class TrainingLoop {
 public:
  static constexpr int S = Env::kObservationDim;
  static constexpr int A = Env::kActionDim;
  using Agent = DDPG<Scalar>;

  TrainingLoop(Env train_env, Env eval_env, const DDPGConfig& agent_config, const TrainingConfig& config,
               std::uint64_t seed)
      : config_((config.validate(), config)),
        seed_(seed),
        train_env_(std::move(train_env)),
        eval_env_(std::move(eval_env)),
        init_rng_(SeedSequence(seed, {0})),
        explore_rng_(SeedSequence(seed, {1})),
        sample_rng_(SeedSequence(seed, {2})),
        reset_rng_(SeedSequence(seed, {3})),
        agent_(S, train_env_.action_low(), train_env_.action_high(), agent_config, init_rng_),
        replay_(S, A, config.replay_capacity),
        batch_(S, A, agent_config.batch_size),
        gaussian_(noise_scale(train_env_, config.noise_sigma)),
        ou_(noise_scale(train_env_, config.noise_sigma), config.ou_theta, config.ou_dt) {
    low_ = train_env_.action_low();
    high_ = train_env_.action_high();
  }

  const TrainingConfig& config() const { return config_; }
  Agent& agent() { return agent_; }
  const ReplayBuffer<Scalar>& replay() const { return replay_; }
  std::uint64_t episodes() const { return episodes_; }
  std::uint64_t env_steps() const { return env_steps_; }

  /// One training episode, then (if eval_episodes > 0) an evaluation.
  EpisodeRecord run_episode() {
    EpisodeRecord record;
    const std::uint64_t reset_seed = reset_rng_.below(std::uint64_t{1} << 31);
    Observation s = train_env_.reset(reset_seed);
    gaussian_.reset();
    ou_.reset();
    double critic_loss_sum = 0, actor_loss_sum = 0;
    std::uint64_t episode_updates = 0;
    for (;;) {
      select_action(s, action_);
      const auto step = train_env_.step(action_);
      replay_.add(s, action_, step.reward, step.observation, step.terminated);
      ++env_steps_;
      record.train_return += step.reward;
      if (env_steps_ > static_cast<std::uint64_t>(config_.warmup_steps)) {
        for (int u = 0; u < config_.updates_per_step; ++u) {
          sample_minibatch(batch_);
          const DDPGUpdateStats stats = agent_.update(batch_);
          critic_loss_sum += stats.critic_loss;
          actor_loss_sum += stats.actor_loss;
          ++episode_updates;
        }
      }
      s = step.observation;
      if (step.terminated || step.truncated) break;
    }
    ++episodes_;
    record.episode = episodes_;
    record.env_steps = env_steps_;
    if (episode_updates > 0) {
      record.critic_loss = critic_loss_sum / static_cast<double>(episode_updates);
      record.actor_loss = actor_loss_sum / static_cast<double>(episode_updates);
    }
    record.updates = agent_.updates();
    if (config_.eval_episodes > 0) record.evaluation = evaluate();
    return record;
  }

  /// Returns of the deterministic policy from the fixed evaluation starts.
  EvaluationResult evaluate() {
    EvaluationResult result;
    result.returns.reserve(config_.eval_episodes);
    Action a;
    for (int i = 0; i < config_.eval_episodes; ++i) {
      Observation s = eval_env_.reset(config_.eval_seed_base + static_cast<std::uint64_t>(i));
      double total = 0;
      for (;;) {
        agent_.act(s, a);
        const auto step = eval_env_.step(a);
        total += step.reward;
        s = step.observation;
        if (step.terminated || step.truncated) break;
      }
      result.returns.push_back(total);
    }
    if (!result.returns.empty()) {
      double sum = 0, sq = 0;
      for (double r : result.returns) sum += r;
      result.mean = sum / static_cast<double>(result.returns.size());
      for (double r : result.returns) sq += (r - result.mean) * (r - result.mean);
      result.stddev = std::sqrt(sq / static_cast<double>(result.returns.size()));
    }
    return result;
  }

  static constexpr char kTag[5] = "TRLP";
  static constexpr std::uint32_t kVersion = 1;

  /// The whole run state between episodes.
  std::string save() const {
    io::BinaryWriter w(kTag, kVersion);
    w.pod(seed_);
    w.pod(episodes_);
    w.pod(env_steps_);
    init_rng_.save(w);
    explore_rng_.save(w);
    sample_rng_.save(w);
    reset_rng_.save(w);
    w.record(agent_.save());
    w.record(replay_.save());
    w.record(gaussian_.save());
    w.record(ou_.save());
    return w.finish();
  }

  void load(std::string_view record) {
    io::BinaryReader r(record, kTag, kVersion, "training run");
    const auto seed = r.pod<std::uint64_t>();
    PGGPM_ENSURE(seed == seed_, "training run: stored run has seed %llu, this one %llu",
                 static_cast<unsigned long long>(seed), static_cast<unsigned long long>(seed_));
    const auto episodes = r.pod<std::uint64_t>(), steps = r.pod<std::uint64_t>();
    Pcg64 init, explore, sample, reset;
    init.load(r);
    explore.load(r);
    sample.load(r);
    reset.load(r);
    const auto agent_record = r.record(), replay_record = r.record(), gaussian_record = r.record(),
               ou_record = r.record();
    r.expect_end();
    agent_.load(agent_record);
    replay_.load(replay_record);
    gaussian_.load(gaussian_record);
    ou_.load(ou_record);
    episodes_ = episodes;
    env_steps_ = steps;
    init_rng_ = init;
    explore_rng_ = explore;
    sample_rng_ = sample;
    reset_rng_ = reset;
  }

 private:
  using Observation = typename Env::Observation;
  using Action = typename Env::Action;

  static Eigen::VectorXd noise_scale(const Env& env, double sigma) {
    const Eigen::VectorXd half = (env.action_high() - env.action_low()) / 2;
    return sigma * half;
  }

  /// Warm-up: uniform in [low, high]. Afterwards: clip(π(s) + N_t, low, high).
  void select_action(const Observation& s, Action& a) {
    if (env_steps_ < static_cast<std::uint64_t>(config_.warmup_steps)) {
      for (int i = 0; i < A; ++i) a[i] = explore_rng_.uniform(low_[i], high_[i]);
      return;
    }
    agent_.act(s, a);
    if (config_.noise == NoiseType::kNone) return;
    Eigen::Matrix<double, A, 1> n;
    if (config_.noise == NoiseType::kGaussian) gaussian_.sample(explore_rng_, n);
    else ou_.sample(explore_rng_, n);
    for (int i = 0; i < A; ++i) a[i] = std::min(std::max(a[i] + n[i], low_[i]), high_[i]);
  }

  /// The minibatch source: R alone for DDPG; Algorithm 2 mixes in R_gp here.
  void sample_minibatch(ReplayBatch<Scalar>& out) { sample_mixed<Scalar>(replay_, nullptr, 0.0, sample_rng_, out); }

  TrainingConfig config_;
  std::uint64_t seed_;
  Env train_env_, eval_env_;
  Pcg64 init_rng_, explore_rng_, sample_rng_, reset_rng_;
  Agent agent_;
  ReplayBuffer<Scalar> replay_;
  ReplayBatch<Scalar> batch_;
  GaussianNoise gaussian_;
  OrnsteinUhlenbeckNoise ou_;
  Eigen::VectorXd low_, high_;
  Action action_;
  std::uint64_t episodes_ = 0, env_steps_ = 0;
};

}  // namespace pggpm::rl
