// SPDX-License-Identifier: MIT
#include "pggpm/rl/model/augmentation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "pendulum_models.hpp"
#include "pggpm/envs/pendulum.hpp"
#include "pggpm/io/record.hpp"
#include "pggpm/rl/ddpg.hpp"
#include "record_mutation.hpp"

namespace pggpm::rl::model {
namespace {

using envs::Pendulum;
using test::TruePendulumModel;
using Acceleration = ModelAugmentation<Pendulum, TruePendulumModel>;

const Eigen::VectorXd kLow = Eigen::VectorXd::Constant(1, -2.0);
const Eigen::VectorXd kHigh = Eigen::VectorXd::Constant(1, 2.0);

struct Policy {
  void operator()(const Eigen::Ref<const Eigen::MatrixXd>& obs, Eigen::Ref<Eigen::MatrixXd> act) const {
    for (Eigen::Index j = 0; j < obs.cols(); ++j) act(0, j) = -1.5 * obs(1, j) - 0.2 * obs(2, j);
  }
};

ModelAugmentationConfig small_config() {
  ModelAugmentationConfig c;
  c.model_buffer_size = 50;
  c.rollout_interval = 10;
  c.rollout_batch = 8;
  c.rollout.horizon = 2;
  c.imaginary_capacity = 5000;
  return c;
}

// Real steps of a Pendulum with a fixed policy; each is given to `acc` (B) and to R,
// with reward +5 (impossible for Pendulum) so that real and imagined samples can be told
// apart.
struct Driver {
  Pendulum env;
  Pendulum::Observation s;
  ReplayBuffer<float> real{3, 1, 10000};
  std::uint64_t imagined = 0;
  explicit Driver(std::uint64_t seed) { s = env.reset(seed); }
  template <class Acc>
  void step(Acc& acc, bool rollout = true) {
    Pendulum::Action a(std::sin(0.1 * static_cast<double>(real.added())));
    const auto r = env.step(a);
    real.add(s, a, 5.0, r.observation, false);
    acc.on_real_transition(s, a, r.reward, r.observation);
    if (rollout) imagined += acc.maybe_rollout(Policy{}, real);
    s = r.done() ? env.reset() : r.observation;
  }
};

TEST(ModelAugmentation, NoRolloutsUntilAModelExistsThenEveryNSteps) {
  Acceleration acc(small_config(), TruePendulumModel{}, kLow, kHigh, Pcg64(1));
  Driver d(3);
  for (int i = 0; i < 60; ++i) d.step(acc);  // B reaches 50 but fitting waits for the episode end
  EXPECT_FALSE(acc.has_model());
  EXPECT_EQ(d.imagined, 0u);
  EXPECT_EQ(acc.model_buffer().size(), 60);
  EXPECT_TRUE(acc.on_episode_end());
  EXPECT_TRUE(acc.has_model());
  EXPECT_EQ(acc.model().samples, 60u);
  EXPECT_EQ(acc.model_buffer().size(), 0);
  EXPECT_EQ(acc.stats().fits, 1u);
  // The step counter already passed N: the very next step rolls out, then every 10th.
  std::vector<int> rollout_steps;
  for (int i = 0; i < 35; ++i) {
    const auto before = d.imagined;
    d.step(acc);
    if (d.imagined != before) {
      rollout_steps.push_back(i);
      EXPECT_EQ(d.imagined - before, 16u);  // 8 branches × k = 2, nothing stopped
    }
  }
  EXPECT_EQ(rollout_steps, (std::vector<int>{0, 10, 20, 30}));
  EXPECT_EQ(acc.stats().imaginary_samples, 64u);
  EXPECT_EQ(acc.imaginary_replay().size(), 64);
  EXPECT_EQ(acc.stats().rollout_batches, 4u);
  // Imagined transitions start from real states (from R) and are scored by the known reward.
  for (Eigen::Index i = 0; i < acc.imaginary_replay().size(); ++i) {
    EXPECT_LE(acc.imaginary_replay().reward(i), 0.0f);
    EXPECT_FALSE(acc.imaginary_replay().terminated(i));
  }
}

TEST(ModelAugmentation, FitWhenFullMidEpisode) {
  ModelAugmentationConfig c = small_config();
  c.fit_at_episode_end = false;
  Acceleration acc(c, TruePendulumModel{}, kLow, kHigh, Pcg64(1));
  Driver d(3);
  for (int i = 0; i < 49; ++i) d.step(acc);
  EXPECT_FALSE(acc.has_model());
  d.step(acc);
  EXPECT_TRUE(acc.has_model());
  EXPECT_EQ(acc.model().samples, 50u);
  EXPECT_FALSE(acc.on_episode_end());
}

TEST(ModelAugmentation, RebuildResetsTheModelIncrementalKeepsIt) {
  for (ModelFitMode mode : {ModelFitMode::kRebuild, ModelFitMode::kIncremental}) {
    ModelAugmentationConfig c = small_config();
    c.fit_mode = mode;
    c.fit_at_episode_end = false;
    Acceleration acc(c, TruePendulumModel{}, kLow, kHigh, Pcg64(1));
    Driver d(3);
    for (int i = 0; i < 150; ++i) d.step(acc, false);
    EXPECT_EQ(acc.stats().fits, 3u);
    if (mode == ModelFitMode::kRebuild) {
      EXPECT_EQ(acc.model().samples, 50u);
      EXPECT_EQ(acc.model().resets, 3u);
    } else {
      EXPECT_EQ(acc.model().samples, 150u);
      EXPECT_EQ(acc.model().resets, 0u);
    }
    EXPECT_EQ(acc.transition_basis_size(), static_cast<Eigen::Index>(acc.model().samples));
  }
}

TEST(ModelAugmentation, FitsBInARandomOrder) {
  ModelAugmentationConfig c = small_config();
  c.model_buffer_size = 100;
  TruePendulumModel model;
  model.added_rewards.reserve(100);
  Acceleration acc(c, std::move(model), kLow, kHigh, Pcg64(4));
  Driver d(3);
  std::vector<double> in_order;
  for (int i = 0; i < 100; ++i) {
    d.step(acc, false);
    in_order.push_back(acc.model_buffer().reward(i));
  }
  acc.on_episode_end();
  const std::vector<double>& added = acc.model().added_rewards;
  ASSERT_EQ(added.size(), 100u);
  EXPECT_NE(added, in_order);
  std::vector<double> a = added, b = in_order;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);  // a permutation of B
}

// A model that predicts s' = 0 and r = 0, so its one-step error on B is the mean square of B.
struct ZeroModel : TruePendulumModel {
  void predict(const Eigen::Ref<const Eigen::MatrixXd>&, const Eigen::Ref<const Eigen::MatrixXd>&,
               Eigen::Ref<Eigen::MatrixXd> next, Eigen::Ref<Eigen::RowVectorXd> next_var,
               Eigen::Ref<Eigen::RowVectorXd> reward, Eigen::Ref<Eigen::RowVectorXd> reward_var) {
    next.setZero();
    next_var.setZero();
    reward.setZero();
    reward_var.setZero();
  }
};

TEST(ModelAugmentation, RecordsTheHeldOutOneStepErrorBeforeEachFit) {
  ModelAugmentationConfig c = small_config();
  c.fit_at_episode_end = false;
  ModelAugmentation<Pendulum, ZeroModel> acc(c, ZeroModel{}, kLow, kHigh, Pcg64(1));
  Driver d(3);
  for (int i = 0; i < 50; ++i) d.step(acc, false);
  EXPECT_TRUE(std::isnan(acc.stats().holdout_observation_mse));  // no model before the first fit
  double obs_sq = 0, rew_sq = 0;
  for (int i = 0; i < 50; ++i) {
    d.step(acc, false);
    if (i < 49) {
      obs_sq += acc.model_buffer().next_observation(i).squaredNorm();
      rew_sq += acc.model_buffer().reward(i) * acc.model_buffer().reward(i);
    } else {
      // The 50th step filled B and fitted; recompute from R's copy of that transition.
      const Eigen::Vector3d n = d.real.next_observation(99).cast<double>();
      obs_sq += n.squaredNorm();
      Pendulum p;  // its reward is the real one: recompute it from R's (s, a)
      const Eigen::Vector3d s = d.real.observation(99).cast<double>();
      p.set_state(std::atan2(s[1], s[0]), s[2]);
      const double r = p.step(Pendulum::Action(d.real.action(99).cast<double>()(0))).reward;
      rew_sq += r * r;
    }
  }
  EXPECT_NEAR(acc.stats().holdout_observation_mse, obs_sq / 150.0, 1e-6);
  EXPECT_NEAR(acc.stats().holdout_reward_mse, rew_sq / 50.0, 1e-3);
}

TEST(ModelAugmentation, PerfectModelHasZeroHeldOutError) {
  ModelAugmentationConfig c = small_config();
  c.fit_at_episode_end = false;
  Acceleration acc(c, TruePendulumModel{}, kLow, kHigh, Pcg64(1));
  Driver d(3);
  for (int i = 0; i < 100; ++i) d.step(acc, false);
  // s' of B came from the true (unrounded) θ, the model re-derives θ from float32 cos/sin.
  EXPECT_LT(acc.stats().holdout_observation_mse, 1e-12);
  EXPECT_LT(acc.stats().holdout_reward_mse, 1e-10);
}

TEST(ModelAugmentation, MinibatchMixesRealAndImaginedByTheFraction) {
  ModelAugmentationConfig c = small_config();
  c.imaginary_fraction = 0.25;
  Acceleration acc(c, TruePendulumModel{}, kLow, kHigh, Pcg64(1));
  Driver d(3);
  ReplayBatch<float> batch(3, 1, 64);
  Pcg64 rng(9);
  for (int i = 0; i < 50; ++i) d.step(acc);
  acc.sample_minibatch(d.real, rng, batch);  // R_gp empty: all real
  EXPECT_EQ((batch.rewards.array() == 5.0f).count(), 64);
  acc.on_episode_end();
  for (int i = 0; i < 20; ++i) d.step(acc);
  ASSERT_GT(acc.imaginary_replay().size(), 0);
  acc.sample_minibatch(d.real, rng, batch);
  EXPECT_EQ((batch.rewards.array() == 5.0f).count(), 48);  // 64 − round(0.25·64)
}

TEST(ModelAugmentation, StartFromNextUsesTheNextObservation) {
  ModelAugmentationConfig c = small_config();
  c.start_from_next = true;
  c.rollout.horizon = 1;
  Acceleration acc(c, TruePendulumModel{}, kLow, kHigh, Pcg64(1));
  Driver d(3);
  for (int i = 0; i < 50; ++i) d.step(acc, false);
  acc.on_episode_end();
  acc.rollout_now(Policy{}, d.real);
  // Every imagined start is some real s' of R (and, for this trajectory, not its first s).
  for (Eigen::Index i = 0; i < acc.imaginary_replay().size(); ++i) {
    bool found = false;
    for (Eigen::Index k = 0; k < d.real.size() && !found; ++k)
      found = test::same3(acc.imaginary_replay().observation(i), d.real.next_observation(k));
    EXPECT_TRUE(found) << i;
  }
}

TEST(ModelAugmentation, SaveLoadResumesBitForBit) {
  ModelAugmentationConfig c = small_config();
  c.rollout.sample_predictions = true;
  TruePendulumModel m;
  m.variance = 1e-3;
  Acceleration a(c, m, kLow, kHigh, Pcg64(1));
  Driver da(3);
  for (int i = 0; i < 120; ++i) {
    da.step(a);
    if (i % 60 == 59) a.on_episode_end();
  }
  const std::string saved = a.save();
  Acceleration b(c, TruePendulumModel{}, kLow, kHigh, Pcg64(999));
  b.load(saved);
  EXPECT_EQ(b.save(), saved);
  Driver db = da;  // the same real world
  for (int i = 0; i < 70; ++i) {
    da.step(a);
    db.step(b);
  }
  a.on_episode_end();
  b.on_episode_end();
  EXPECT_EQ(a.save(), b.save());
  EXPECT_GT(a.stats().imaginary_samples, 0u);

  // Corrupt or mismatched records are refused and leave the component unchanged.
  std::string corrupt = saved;
  corrupt[corrupt.size() / 2] ^= 1;
  const std::string before = b.save();
  EXPECT_THROW(b.load(corrupt), Error);
  ModelAugmentationConfig other = c;
  other.model_buffer_size = 51;
  Acceleration d(other, TruePendulumModel{}, kLow, kHigh, Pcg64(1));
  EXPECT_THROW(d.load(saved), Error);
  EXPECT_EQ(b.save(), before);
}

// A Pendulum whose observations with cos θ below 0.9 are terminal, so that rollouts and
// value expansion end branches there.
struct EndingPendulum : Pendulum {
  static bool terminal_observation(const Observation& s) { return s[0] < 0.9; }
};
using EndingAcceleration = ModelAugmentation<EndingPendulum, TruePendulumModel>;

// What the rollouts and the value-expanded targets imagined is kept in stats(), saved in
// the record (MAUG v3), and starts at zero when an older record is read.
TEST(ModelAugmentation, KeepsTerminalBranchesAndValueExpansionCounts) {
  static_assert(envs::has_terminal_observation_v<EndingPendulum>);
  ModelAugmentationConfig c = small_config();
  c.rollout.horizon = 5;
  c.value_expansion.horizon = 3;
  DDPGConfig dc;
  dc.actor_hidden = {8};
  dc.critic_hidden = {8};
  dc.batch_size = 16;
  Pcg64 agent_rng(2);
  DDPG<float> agent(3, kLow, kHigh, dc, agent_rng);
  EndingAcceleration acc(c, TruePendulumModel{}, kLow, kHigh, Pcg64(4), dc.batch_size);
  Driver d(0);
  for (int i = 0; i < 150; ++i) {
    d.step(acc);
    if (i % 60 == 59) acc.on_episode_end();  // fits at i = 59 and 119
  }
  const ModelAugmentationStats& st = acc.stats();
  ASSERT_GT(st.rollout_batches, 0u);
  // Each terminal branch stored exactly one terminal transition (R_gp never wrapped).
  ASSERT_LT(acc.imaginary_replay().size(), c.imaginary_capacity);
  std::uint64_t terminal_samples = 0;
  for (Eigen::Index i = 0; i < acc.imaginary_replay().size(); ++i)
    terminal_samples += acc.imaginary_replay().terminated(i);
  EXPECT_GT(st.terminated, 0u);
  EXPECT_EQ(st.terminated, terminal_samples);
  EXPECT_LT(st.terminated, st.rollout_batches * static_cast<std::uint64_t>(c.rollout_batch));

  ASSERT_TRUE(acc.expands_targets());
  ReplayBatch<float> batch(3, 1, dc.batch_size);
  Eigen::RowVectorXf y(dc.batch_size);
  Pcg64 rng(9);
  ImaginedStats sum;
  for (int k = 0; k < 3; ++k) {
    acc.sample_minibatch(d.real, rng, batch);
    sum += acc.expand_targets(agent, batch, y);
  }
  EXPECT_EQ(st.expanded_batches, 3u);
  EXPECT_GT(sum.transitions, 0u);
  EXPECT_GT(sum.terminated, 0u);
  EXPECT_EQ(st.expansion.transitions, sum.transitions);
  EXPECT_EQ(st.expansion.terminated, sum.terminated);
  EXPECT_EQ(st.expansion.stopped_variance, sum.stopped_variance);
  EXPECT_EQ(st.expansion.stopped_invalid, sum.stopped_invalid);

  // The counts survive save and load.
  const std::string saved = acc.save();
  EndingAcceleration b(c, TruePendulumModel{}, kLow, kHigh, Pcg64(5), dc.batch_size);
  b.load(saved);
  EXPECT_EQ(b.stats().terminated, st.terminated);
  EXPECT_EQ(b.stats().expanded_batches, 3u);
  EXPECT_EQ(b.stats().expansion.transitions, sum.transitions);
  EXPECT_EQ(b.stats().expansion.terminated, sum.terminated);

  // Version 2 is version 3 without the six counts (after the fingerprint, the step
  // counter and the eight earlier counters): it loads, with those counts at zero and
  // everything else as saved.
  const std::size_t at = io::kHeaderSize + 3 * 8 + 8 + 8 * 8;
  std::string v2 = saved;
  v2.erase(at, 6 * 8);
  const std::uint32_t two = 2;
  std::memcpy(&v2[12], &two, 4);
  v2 = test::resealed(v2);
  EndingAcceleration old(c, TruePendulumModel{}, kLow, kHigh, Pcg64(5), dc.batch_size);
  old.load(v2);
  EXPECT_EQ(old.stats().terminated, 0u);
  EXPECT_EQ(old.stats().expanded_batches, 0u);
  EXPECT_EQ(old.stats().expansion.transitions, 0u);
  EXPECT_EQ(old.stats().imaginary_samples, st.imaginary_samples);
  EXPECT_EQ(old.stats().fits, st.fits);
  EXPECT_EQ(old.imaginary_replay().size(), acc.imaginary_replay().size());
  // A version-2 record holding the six counts is refused (the fields do not line up).
  std::string wrong = saved;
  std::memcpy(&wrong[12], &two, 4);
  EXPECT_THROW(old.load(test::resealed(wrong)), Error);
}

// The optimism schedule (docs/spec.md §5.7): β₀ 2^(−n/h) after n real transitions, and the
// rollouts store exactly that bonus on top of the reward a β = 0 twin stores.
TEST(ModelAugmentation, OptimismHalvesEveryHalfLifeOfRealSteps) {
  ModelAugmentationConfig c = small_config();
  c.rollout.optimism = 8;
  c.rollout.optimism_half_life = 40;
  ModelAugmentationConfig plain_config = small_config();
  TruePendulumModel model;
  model.variance = 0.09;  // √v = 0.3
  Acceleration acc(c, model, kLow, kHigh, Pcg64(1)), plain(plain_config, model, kLow, kHigh, Pcg64(1));
  EXPECT_EQ(acc.optimism(), 8.0);
  EXPECT_EQ(plain.optimism(), 0.0);
  Driver d(3), e(3);
  for (int i = 0; i < 40; ++i) d.step(acc, false), e.step(plain, false);
  EXPECT_DOUBLE_EQ(acc.optimism(), 4.0);
  for (int i = 0; i < 60; ++i) d.step(acc, false), e.step(plain, false);
  const double beta = 8.0 / (4.0 * std::sqrt(2.0));  // n = 100 = 2.5 h
  EXPECT_DOUBLE_EQ(acc.optimism(), beta);
  ASSERT_TRUE(acc.on_episode_end());
  ASSERT_TRUE(plain.on_episode_end());
  acc.rollout_now(Policy{}, d.real);
  plain.rollout_now(Policy{}, e.real);
  ASSERT_EQ(acc.imaginary_replay().size(), 16);
  ASSERT_EQ(plain.imaginary_replay().size(), 16);
  for (Eigen::Index i = 0; i < 16; ++i) {
    EXPECT_EQ(acc.imaginary_replay().next_observation(i), plain.imaginary_replay().next_observation(i)) << i;
    const double r = plain.imaginary_replay().reward(i);
    EXPECT_NEAR(acc.imaginary_replay().reward(i), r + beta * 0.3, 1e-5 * (1 + std::abs(r))) << i;
  }
  // Constant without a half-life.
  c.rollout.optimism_half_life = 0;
  Acceleration constant(c, model, kLow, kHigh, Pcg64(1));
  Driver f(3);
  for (int i = 0; i < 100; ++i) f.step(constant, false);
  EXPECT_EQ(constant.optimism(), 8.0);
}

TEST(ModelAugmentation, RejectsInvalidConfiguration) {
  auto make = [](ModelAugmentationConfig c) { Acceleration acc(c, TruePendulumModel{}, kLow, kHigh, Pcg64(1)); };
  ModelAugmentationConfig c = small_config();
  c.model_buffer_size = 0;
  EXPECT_THROW(make(c), Error);
  c = small_config();
  c.imaginary_fraction = 1.5;
  EXPECT_THROW(make(c), Error);
  c = small_config();
  c.rollout_interval = 0;
  EXPECT_THROW(make(c), Error);
  c = small_config();
  c.rollout.horizon = 0;
  EXPECT_THROW(make(c), Error);
  for (const double h : {-1.0, double(NAN), double(INFINITY)}) {
    c = small_config();
    c.rollout.optimism_half_life = h;
    EXPECT_THROW(make(c), Error) << h;
  }
  Acceleration acc(small_config(), TruePendulumModel{}, kLow, kHigh, Pcg64(1));
  ReplayBuffer<float> real(3, 1, 10);
  EXPECT_THROW(acc.rollout_now(Policy{}, real), Error);  // no model yet
}

}  // namespace
}  // namespace pggpm::rl::model
