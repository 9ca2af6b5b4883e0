// SPDX-License-Identifier: MIT
#include "pggpm/rl/model/imaginary_rollout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "pendulum_models.hpp"
#include "pggpm/envs/pendulum.hpp"

namespace pggpm::rl::model {
namespace {

using envs::Pendulum;
using test::DriftModel;
using test::TruePendulumModel;

const Eigen::VectorXd kLow = Eigen::VectorXd::Constant(1, -2.0);
const Eigen::VectorXd kHigh = Eigen::VectorXd::Constant(1, 2.0);

// A smooth deterministic policy (any function of the observation will do).
double policy(double c, double s, double w) { return 2.5 * std::tanh(0.7 * s - 0.4 * w + 0.3 * c); }

struct Policy {
  void operator()(const Eigen::Ref<const Eigen::MatrixXd>& obs, Eigen::Ref<Eigen::MatrixXd> act) const {
    for (Eigen::Index j = 0; j < obs.cols(); ++j) act(0, j) = policy(obs(0, j), obs(1, j), obs(2, j));
  }
};

// Real start observations: gymnasium resets.
Eigen::MatrixXd pendulum_starts(int n, std::uint64_t seed0 = 100) {
  Eigen::MatrixXd starts(3, n);
  Pendulum env;
  for (int j = 0; j < n; ++j) {
    const Pendulum::Observation o = env.reset(seed0 + static_cast<std::uint64_t>(j));
    for (int i = 0; i < 3; ++i) starts(i, j) = o[i];  // element loop: GCC 12 AVX-512 false warning
  }
  return starts;
}

TEST(ImaginaryRollout, PerfectModelTransitionsAreRealPendulumSteps) {
  ImaginaryRolloutConfig config;
  RewardSource reward = RewardSource::kAuto;
  config.horizon = 5;
  config.noise_sigma = 0.3;
  reward = RewardSource::kLearned;  // the model's reward: the real step's
  config.project = false;           // the true dynamics already give valid observations
  const int n = 16;
  ImaginaryRollout<Pendulum> rollout(config, kLow, kHigh, n, reward);
  TruePendulumModel model;
  ReplayBuffer<float> out(3, 1, 1000);
  Pcg64 rng(7);
  const Eigen::MatrixXd starts = pendulum_starts(n);
  const RolloutStats stats = rollout.run(starts, Policy{}, model, rng, out);
  ASSERT_EQ(stats.transitions, 5u * n);
  ASSERT_EQ(out.size(), 5 * n);

  Pcg64 noise(7);  // replays the documented draw order: one normal per branch and step
  for (int t = 0; t < 5; ++t) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Index i = t * n + j;
      const Eigen::Vector3d s = out.observation(i).cast<double>();
      const double a = out.action(i).cast<double>()(0);
      // The start of each branch is the real observation, then the previous s'.
      if (t == 0) {
        EXPECT_TRUE(test::same3(s, starts.col(j))) << j;
      } else {
        EXPECT_TRUE(test::same3(s, out.next_observation(i - n))) << i;
      }
      // The action is clip(π(s) + 0.3·2·ε), rounded to float.
      const double expected_a = std::min(2.0, std::max(-2.0, policy(s[0], s[1], s[2]) + 0.6 * noise.normal()));
      EXPECT_EQ(a, static_cast<double>(static_cast<float>(expected_a))) << i;
      // (s, a) → (r, s') is exactly one real Pendulum step from (atan2(sin, cos), θ̇).
      Pendulum real;
      real.set_state(std::atan2(s[1], s[0]), s[2]);
      const auto step = real.step(Pendulum::Action(a));
      EXPECT_TRUE(test::same3(out.next_observation(i), step.observation)) << i;
      EXPECT_EQ(out.reward(i), static_cast<float>(step.reward)) << i;
      EXPECT_FALSE(out.terminated(i));
    }
  }
}

TEST(ImaginaryRollout, KnownRewardIsTheEnvironmentsRewardFunction) {
  ImaginaryRolloutConfig config;
  RewardSource reward = RewardSource::kAuto;
  config.horizon = 3;
  reward = RewardSource::kKnown;
  ImaginaryRollout<Pendulum> rollout(config, kLow, kHigh, 8, reward);
  TruePendulumModel model;
  ReplayBuffer<float> out(3, 1, 100);
  Pcg64 rng(3);
  rollout.run(pendulum_starts(8), Policy{}, model, rng, out);
  ASSERT_EQ(out.size(), 24);
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    const Pendulum::Observation s = out.observation(i).cast<double>();
    const Pendulum::Action a = out.action(i).cast<double>();
    const double c = s[0], sn = s[1], w = s[2], u = a[0];
    const double angle = std::atan2(sn, c);
    const double expected = -(angle * angle + 0.1 * w * w + 0.001 * u * u);  // written out here
    EXPECT_EQ(out.reward(i), static_cast<float>(expected)) << i;
    Pendulum real;
    real.set_state(angle, w);
    EXPECT_NEAR(out.reward(i), real.step(a).reward, 1e-4) << i;
  }
}

TEST(ImaginaryRollout, PredictionsAreProjectedOntoValidObservations) {
  DriftModel model;
  model.scale = Eigen::Vector3d(2.0, 2.0, 1.0);  // breaks cos² + sin² = 1
  model.drift = Eigen::Vector3d(0, 0, 5.0);      // pushes θ̇ past 8
  ImaginaryRolloutConfig config;
  config.horizon = 3;
  config.noise_sigma = 0;
  const Eigen::MatrixXd starts = pendulum_starts(4);
  for (bool project : {true, false}) {
    config.project = project;
    ImaginaryRollout<Pendulum> rollout(config, kLow, kHigh, 4);
    ReplayBuffer<float> out(3, 1, 100);
    Pcg64 rng(1);
    rollout.run(starts, Policy{}, model, rng, out);
    ASSERT_EQ(out.size(), 12);
    for (Eigen::Index i = 0; i < out.size(); ++i) {
      const Eigen::Vector3d s = out.observation(i).cast<double>(), n = out.next_observation(i).cast<double>();
      if (project) {
        EXPECT_NEAR(std::hypot(n[0], n[1]), 1.0, 1e-6) << i;
        EXPECT_NEAR(std::atan2(n[1], n[0]), std::atan2(s[1], s[0]), 1e-6) << i;  // direction kept
        EXPECT_EQ(n[2], std::min(8.0, static_cast<double>(static_cast<float>(s[2] + 5.0)))) << i;
      } else {
        EXPECT_NEAR(n[0], 2 * s[0], 1e-6 * std::abs(s[0]) + 1e-30) << i;
        EXPECT_NEAR(n[2], s[2] + 5.0, 1e-5) << i;
      }
    }
    if (!project) {
      EXPECT_GT(out.next_observation(11)[2], 8.0f);
    }
  }
}

TEST(ImaginaryRollout, BranchStopsWhenVariancePassesTheBound) {
  DriftModel model;  // θ̇ += 1 per step, variance = input θ̇
  ImaginaryRolloutConfig config;
  RewardSource reward = RewardSource::kAuto;
  config.horizon = 5;
  config.noise_sigma = 0;
  config.project = false;
  config.max_variance = 1.2;
  ImaginaryRollout<Pendulum> rollout(config, kLow, kHigh, 4, reward);
  Eigen::MatrixXd starts(3, 4);
  for (int j = 0; j < 4; ++j) starts.col(j) << 1.0, 0.0, 0.5 * j;
  ReplayBuffer<float> out(3, 1, 100);
  Pcg64 rng(1);
  const RolloutStats stats = rollout.run(starts, Policy{}, model, rng, out);
  // Variances along each branch: (0, 1, 2), (0.5, 1.5), (1, 2), (1.5): 2 + 1 + 1 + 0 kept.
  EXPECT_EQ(stats.transitions, 4u);
  EXPECT_EQ(stats.stopped_variance, 4u);
  ASSERT_EQ(out.size(), 4);
  const double expected_start[4] = {0.0, 0.5, 1.0, 1.0};  // step-major: t = 0 (3 branches), t = 1
  for (int i = 0; i < 4; ++i) EXPECT_EQ(out.observation(i)[2], expected_start[i]) << i;

  // The reward model's variance counts as well when the model's reward is used.
  config.max_variance = 100;
  reward = RewardSource::kLearned;
  model.reward_variance = 200;
  ImaginaryRollout<Pendulum> with_reward(config, kLow, kHigh, 4, reward);
  ReplayBuffer<float> out2(3, 1, 100);
  EXPECT_EQ(with_reward.run(starts, Policy{}, model, rng, out2).transitions, 0u);
  EXPECT_EQ(out2.size(), 0);
}

TEST(ImaginaryRollout, NonFinitePredictionStopsTheBranch) {
  DriftModel model;
  model.nan_above = 1.5;
  ImaginaryRolloutConfig config;
  config.horizon = 4;
  config.noise_sigma = 0;
  config.project = false;
  ImaginaryRollout<Pendulum> rollout(config, kLow, kHigh, 2);
  Eigen::MatrixXd starts(3, 2);
  starts << 1, 1, 0, 0, 0, 1;  // θ̇ = 0 and 1
  ReplayBuffer<float> out(3, 1, 100);
  Pcg64 rng(1);
  const RolloutStats stats = rollout.run(starts, Policy{}, model, rng, out);
  // Branch θ̇0 = 0: inputs 0, 1, 2 → NaN at the third step; θ̇0 = 1: inputs 1, 2 → NaN at the second.
  EXPECT_EQ(stats.transitions, 3u);
  EXPECT_EQ(stats.stopped_invalid, 2u);
  for (Eigen::Index i = 0; i < out.size(); ++i) EXPECT_TRUE(out.next_observation(i).allFinite());
}

// A prediction finite in double but beyond float's range stops the branch too (storing
// it would round it to infinity, which the float replay buffer refuses).
TEST(ImaginaryRollout, PredictionBeyondTheStoredPrecisionStopsTheBranch) {
  DriftModel model;
  model.reward_value = -1e39;
  ImaginaryRolloutConfig config;
  RewardSource reward = RewardSource::kAuto;
  config.horizon = 3;
  config.noise_sigma = 0;
  reward = RewardSource::kLearned;
  ImaginaryRollout<Pendulum> rollout(config, kLow, kHigh, 2, reward);
  const Eigen::MatrixXd starts = pendulum_starts(2);
  ReplayBuffer<float> out(3, 1, 100);
  Pcg64 rng(1);
  const RolloutStats stats = rollout.run(starts, Policy{}, model, rng, out);
  EXPECT_EQ(stats.transitions, 0u);
  EXPECT_EQ(stats.stopped_invalid, 2u);
  EXPECT_EQ(out.size(), 0);
  // In double precision the same prediction is representable and stored.
  ImaginaryRollout<Pendulum, double> wide(config, kLow, kHigh, 2, reward);
  ReplayBuffer<double> out_double(3, 1, 100);
  EXPECT_EQ(wide.run(starts, Policy{}, model, rng, out_double).transitions, 6u);
}

// An environment with only some of the model-rollout hooks (envs/environment.hpp): no
// known reward, and an observation that ends the episode (θ̇ ≥ 2.5 here).
struct NoRewardTerminalEnv {
  static constexpr int kObservationDim = 3;
  static constexpr int kActionDim = 1;
  using Observation = Eigen::Matrix<double, 3, 1>;
  using Action = Eigen::Matrix<double, 1, 1>;
  static bool terminal_observation(const Observation& obs) { return obs(2) >= 2.5; }
};
static_assert(!envs::has_known_reward_v<NoRewardTerminalEnv>);
static_assert(!envs::has_observation_projection_v<NoRewardTerminalEnv>);
static_assert(envs::has_terminal_observation_v<NoRewardTerminalEnv>);

TEST(ImaginaryRollout, WithoutAKnownRewardTheRewardModelScores) {
  ImaginaryRolloutConfig config;
  RewardSource reward = RewardSource::kAuto;
  reward = RewardSource::kKnown;
  EXPECT_THROW((ImaginaryRollout<NoRewardTerminalEnv>(config, kLow, kHigh, 2, reward)), Error);
  // kAuto: the learned reward here, the known one where the environment has it.
  EXPECT_TRUE((ImaginaryRollout<NoRewardTerminalEnv>(config, kLow, kHigh, 2)).learned_reward());
  EXPECT_FALSE((ImaginaryRollout<Pendulum>(config, kLow, kHigh, 2)).learned_reward());
  EXPECT_TRUE((ImaginaryRollout<Pendulum>(config, kLow, kHigh, 2, RewardSource::kLearned)).learned_reward());
  reward = RewardSource::kLearned;
  config.noise_sigma = 0;
  ImaginaryRollout<NoRewardTerminalEnv> rollout(config, kLow, kHigh, 1, reward);
  DriftModel model;
  model.reward_value = -3.25;
  Eigen::MatrixXd starts(3, 1);
  starts << 1, 0, 0;
  ReplayBuffer<float> out(3, 1, 10);
  Pcg64 rng(1);
  const RolloutStats stats = rollout.run(starts, Policy{}, model, rng, out);
  ASSERT_EQ(stats.transitions, 1u);
  EXPECT_EQ(out.reward(0), -3.25f);
  EXPECT_FALSE(out.terminated(0));
}

TEST(ImaginaryRollout, TerminalObservationEndsTheBranchWithATerminalTransition) {
  ImaginaryRolloutConfig config;
  RewardSource reward = RewardSource::kAuto;
  reward = RewardSource::kLearned;
  config.noise_sigma = 0;
  config.horizon = 10;
  ImaginaryRollout<NoRewardTerminalEnv> rollout(config, kLow, kHigh, 2, reward);
  DriftModel model;  // θ̇ += 1 per step
  Eigen::MatrixXd starts(3, 2);
  starts << 1, 1, 0, 0, 0, 1;  // θ̇ = 0 and 1
  ReplayBuffer<float> out(3, 1, 100);
  Pcg64 rng(1);
  const RolloutStats stats = rollout.run(starts, Policy{}, model, rng, out);
  // θ̇0 = 0: 0→1, 1→2, 2→3 (terminal); θ̇0 = 1: 1→2, 2→3 (terminal). Step-major order.
  ASSERT_EQ(stats.transitions, 5u);
  EXPECT_EQ(stats.terminated, 2u);
  const bool expected_terminal[5] = {false, false, false, true, true};
  const double expected_next[5] = {1, 2, 2, 3, 3};
  for (Eigen::Index i = 0; i < 5; ++i) {
    EXPECT_EQ(out.terminated(i), expected_terminal[i]) << i;
    EXPECT_EQ(out.next_observation(i)(2), expected_next[i]) << i;
  }
}

// An environment whose known reward needs the next observation.
struct TransitionRewardEnv {
  static constexpr int kObservationDim = 3;
  static constexpr int kActionDim = 1;
  using Observation = Eigen::Matrix<double, 3, 1>;
  using Action = Eigen::Matrix<double, 1, 1>;
  static double transition_reward(const Observation& s, const Action& a, const Observation& next) {
    return 10 * next(2) - s(2) + a(0);
  }
};

TEST(ImaginaryRollout, TransitionRewardScoresWithTheStoredNextObservation) {
  ImaginaryRolloutConfig config;
  RewardSource reward = RewardSource::kAuto;
  reward = RewardSource::kKnown;
  config.noise_sigma = 0;
  config.horizon = 2;
  ImaginaryRollout<TransitionRewardEnv> rollout(config, kLow, kHigh, 1, reward);
  DriftModel model;  // θ̇ += 1; its reward (−1) must not be used
  Eigen::MatrixXd starts(3, 1);
  starts << 1, 0, 0.5;
  ReplayBuffer<float> out(3, 1, 10);
  Pcg64 rng(1);
  ASSERT_EQ(rollout.run(starts, Policy{}, model, rng, out).transitions, 2u);
  for (Eigen::Index i = 0; i < 2; ++i) {
    const double expected = 10.0 * out.next_observation(i)(2) - out.observation(i)(2) + out.action(i)(0);
    EXPECT_FLOAT_EQ(out.reward(i), static_cast<float>(expected)) << i;
  }
  EXPECT_FLOAT_EQ(out.next_observation(1)(2), 2.5f);
}

TEST(ImaginaryRollout, SampledPredictionsHaveThePredictedSpread) {
  TruePendulumModel model;
  model.variance = 0.04;  // σ = 0.2
  ImaginaryRolloutConfig config;
  RewardSource reward = RewardSource::kAuto;
  config.noise_sigma = 0;
  config.project = false;
  reward = RewardSource::kLearned;
  const int n = 512;
  const Eigen::MatrixXd starts = pendulum_starts(n);
  ReplayBuffer<float> mean_out(3, 1, n), sampled_out(3, 1, n);
  Pcg64 rng(11);
  ImaginaryRollout<Pendulum>(config, kLow, kHigh, n, reward).run(starts, Policy{}, model, rng, mean_out);
  config.sample_predictions = true;
  ImaginaryRollout<Pendulum>(config, kLow, kHigh, n, reward).run(starts, Policy{}, model, rng, sampled_out);
  double sum = 0, sq = 0, rsq = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d d = (sampled_out.next_observation(i) - mean_out.next_observation(i)).cast<double>();
    sum += d.sum();
    sq += d.squaredNorm();
    const double dr = sampled_out.reward(i) - mean_out.reward(i);
    rsq += dr * dr;
  }
  const double m = sum / (3 * n), sd = std::sqrt(sq / (3 * n)), rsd = std::sqrt(rsq / n);
  EXPECT_NEAR(m, 0.0, 0.03);  // 4σ/√1536 ≈ 0.02
  EXPECT_NEAR(sd, 0.2, 0.02);
  EXPECT_NEAR(rsd, 0.2, 0.03);
}

// The optimism bonus: every stored reward is the reward without it plus β √v, for the
// known reward and the learned one alike; the transitions themselves do not change.
TEST(ImaginaryRollout, OptimismAddsBetaTimesThePredictiveStandardDeviationToEachReward) {
  TruePendulumModel model;
  model.variance = 0.09;  // √v = 0.3
  for (const bool known : {true, false}) {
    ImaginaryRolloutConfig config;
    RewardSource reward = RewardSource::kAuto;
    config.horizon = 3;
    config.noise_sigma = 0;
    reward = known ? RewardSource::kKnown : RewardSource::kLearned;
    const Eigen::MatrixXd starts = pendulum_starts(8);
    ReplayBuffer<float> plain(3, 1, 100), optimistic(3, 1, 100);
    Pcg64 rng_a(4), rng_b(4);
    ImaginaryRollout<Pendulum>(config, kLow, kHigh, 8, reward).run(starts, Policy{}, model, rng_a, plain);
    config.optimism = 2.5;
    ImaginaryRollout<Pendulum>(config, kLow, kHigh, 8, reward).run(starts, Policy{}, model, rng_b, optimistic);
    ASSERT_EQ(plain.size(), 24);
    ASSERT_EQ(optimistic.size(), 24);
    for (Eigen::Index i = 0; i < plain.size(); ++i) {
      EXPECT_EQ(optimistic.observation(i), plain.observation(i)) << i;
      EXPECT_EQ(optimistic.next_observation(i), plain.next_observation(i)) << i;
      EXPECT_EQ(optimistic.action(i), plain.action(i)) << i;
      // Both rounded to float from the same double sums: equal up to that rounding.
      EXPECT_NEAR(optimistic.reward(i), plain.reward(i) + 2.5 * 0.3, 1e-5 * (1 + std::abs(plain.reward(i))))
          << (known ? "known" : "learned") << " reward, transition " << i;
    }
  }
}

// run()'s explicit β (a schedule's current value) is the configured β's twin.
TEST(ImaginaryRollout, ExplicitOptimismEqualsTheConfiguredOne) {
  TruePendulumModel model;
  model.variance = 0.04;
  ImaginaryRolloutConfig config;
  config.horizon = 2;
  const Eigen::MatrixXd starts = pendulum_starts(6);
  ReplayBuffer<float> configured(3, 1, 100), explicit_beta(3, 1, 100);
  Pcg64 rng_a(9), rng_b(9);
  config.optimism = 1.75;
  ImaginaryRollout<Pendulum>(config, kLow, kHigh, 6).run(starts, Policy{}, model, rng_a, configured);
  config.optimism = 0;
  ImaginaryRollout<Pendulum> rollout(config, kLow, kHigh, 6);
  rollout.run(starts, Policy{}, model, rng_b, explicit_beta, 2, 1.75);
  EXPECT_EQ(configured.save(), explicit_beta.save());
  ReplayBuffer<float> out(3, 1, 100);
  for (const double beta : {-1.0, double(NAN), double(INFINITY)})
    EXPECT_THROW(rollout.run(starts, Policy{}, model, rng_b, out, 2, beta), Error) << beta;
}

// The cap: each step's bonus is min(β √v, cap); above it every uncertain step gets the cap,
// below it the bonus is untouched.
TEST(ImaginaryRollout, OptimismCapBoundsEachStepsBonus) {
  TruePendulumModel model;
  model.variance = 0.09;  // √v = 0.3, β √v = 0.75
  ImaginaryRolloutConfig config;
  config.horizon = 2;
  config.noise_sigma = 0;
  const Eigen::MatrixXd starts = pendulum_starts(5);
  const auto rewards = [&](double cap) {
    config.optimism = cap < 0 ? 0 : 2.5;
    config.optimism_cap = cap < 0 ? INFINITY : cap;
    ReplayBuffer<float> out(3, 1, 100);
    Pcg64 rng(2);
    ImaginaryRollout<Pendulum>(config, kLow, kHigh, 5).run(starts, Policy{}, model, rng, out);
    std::vector<double> r;
    for (Eigen::Index i = 0; i < out.size(); ++i) r.push_back(out.reward(i));
    return r;
  };
  const std::vector<double> plain = rewards(-1), capped = rewards(0.5), loose = rewards(1.0);
  ASSERT_EQ(plain.size(), 10u);
  for (std::size_t i = 0; i < plain.size(); ++i) {
    EXPECT_NEAR(capped[i], plain[i] + 0.5, 1e-5 * (1 + std::abs(plain[i]))) << i;
    EXPECT_NEAR(loose[i], plain[i] + 0.75, 1e-5 * (1 + std::abs(plain[i]))) << i;
  }
  for (const double cap : {-1.0, double(NAN)}) {
    ImaginaryRolloutConfig bad;
    bad.optimism_cap = cap;
    EXPECT_THROW(ImaginaryRollout<Pendulum>(bad, kLow, kHigh, 4), Error) << cap;
  }
}

TEST(ImaginaryRollout, SameSeedSameTransitionsBitForBit) {
  ImaginaryRolloutConfig config;
  config.horizon = 3;
  config.sample_predictions = true;
  TruePendulumModel model;
  model.variance = 0.01;
  const Eigen::MatrixXd starts = pendulum_starts(10);
  auto run = [&](std::uint64_t seed) {
    ImaginaryRollout<Pendulum> rollout(config, kLow, kHigh, 10);
    ReplayBuffer<float> out(3, 1, 100);
    Pcg64 rng(seed);
    rollout.run(starts, Policy{}, model, rng, out);
    return out.save();
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(ImaginaryRollout, RejectsBadInput) {
  ImaginaryRolloutConfig bad;
  bad.horizon = 0;
  EXPECT_THROW(ImaginaryRollout<Pendulum>(bad, kLow, kHigh, 4), Error);
  bad = {};
  bad.max_variance = NAN;
  EXPECT_THROW(ImaginaryRollout<Pendulum>(bad, kLow, kHigh, 4), Error);
  bad = {};
  bad.noise_sigma = -1;
  EXPECT_THROW(ImaginaryRollout<Pendulum>(bad, kLow, kHigh, 4), Error);
  for (const double optimism : {-0.5, double(NAN), double(INFINITY)}) {
    bad = {};
    bad.optimism = optimism;
    EXPECT_THROW(ImaginaryRollout<Pendulum>(bad, kLow, kHigh, 4), Error) << optimism;
  }
  EXPECT_THROW(ImaginaryRollout<Pendulum>({}, kHigh, kLow, 4), Error);
  EXPECT_THROW(ImaginaryRollout<Pendulum>({}, kLow, kHigh, 0), Error);

  ImaginaryRollout<Pendulum> rollout({}, kLow, kHigh, 4);
  TruePendulumModel model;
  ReplayBuffer<float> out(3, 1, 100);
  Pcg64 rng(1);
  EXPECT_THROW(rollout.run(Eigen::MatrixXd::Zero(2, 4), Policy{}, model, rng, out), Error);  // rows
  EXPECT_THROW(rollout.run(pendulum_starts(5), Policy{}, model, rng, out), Error);           // too many
  Eigen::MatrixXd nan_start = pendulum_starts(2);
  nan_start(2, 1) = NAN;
  EXPECT_THROW(rollout.run(nan_start, Policy{}, model, rng, out), Error);
  ReplayBuffer<float> wrong(4, 1, 10);
  EXPECT_THROW(rollout.run(pendulum_starts(2), Policy{}, model, rng, wrong), Error);
  EXPECT_EQ(out.size(), 0);
}

}  // namespace
}  // namespace pggpm::rl::model
