// SPDX-License-Identifier: MIT
// Rollouts, the augmentation component's per-step calls and its fit allocate nothing.
#include "no_malloc.hpp"  // first: the guard, live in Release too

#include <gtest/gtest.h>

#include "pendulum_models.hpp"
#include "pggpm/envs/pendulum.hpp"
#include "pggpm/rl/ddpg.hpp"
#include "pggpm/rl/ddpg_actor.hpp"
#include "pggpm/rl/model/augmentation.hpp"
#include "pggpm/rl/model/imaginary_rollout.hpp"

namespace pggpm::rl::model {
namespace {

using envs::Pendulum;

TEST(RLModelNoMalloc, RolloutAugmentationStepAndFit) {
  const Eigen::VectorXd low = Eigen::VectorXd::Constant(1, -2), high = Eigen::VectorXd::Constant(1, 2);
  DDPGConfig dc;
  dc.actor_hidden = {32, 32};
  dc.critic_hidden = {32, 32};
  dc.batch_size = 16;
  Pcg64 init(1);
  DDPG<float> agent(3, low, high, dc, init);
  DDPGActor<float> actor(agent);

  ModelAugmentationConfig c;
  c.model_buffer_size = 40;
  c.fit_at_episode_end = false;
  c.rollout_interval = 5;
  c.rollout_batch = 40;  // more branches than the actor's batch: chunked
  c.rollout.horizon = 3;
  c.rollout.sample_predictions = true;
  c.reward_source = RewardSource::kLearned;
  c.rollout.max_variance = 1.0;
  c.rollout.optimism = 5;  // the exploration bonus and its schedule (docs/spec.md §5.7)
  c.rollout.optimism_half_life = 50;
  ModelAugmentation<Pendulum, test::TruePendulumModel> acc(c, test::TruePendulumModel{}, low, high, Pcg64(2));
  ReplayBuffer<float> real(3, 1, 1000);
  ReplayBatch<float> batch(3, 1, 16);
  Pendulum env;
  Pendulum::Observation s = env.reset(5);
  Pendulum::Action a;
  Pcg64 rng(3);
  std::uint64_t imagined = 0;
  {
    test::NoMallocScope guard;
    for (int t = 0; t < 100; ++t) {
      a[0] = std::sin(0.3 * t);
      const auto r = env.step(a);
      real.add(s, a, r.reward, r.observation, false);
      acc.on_real_transition(s, a, r.reward, r.observation);  // fits at t = 39, 79
      imagined += acc.maybe_rollout(actor, real);
      acc.sample_minibatch(real, rng, batch);
      s = r.observation;
    }
    acc.on_episode_end();
  }
  // Value-expanded targets, with the variance gate and weights on (the buffers are the
  // component's, sized at construction).
  c.value_expansion.horizon = 3;
  c.value_expansion.max_variance = 1.0;
  c.value_expansion.prior_variance = 2.0;
  ModelAugmentation<Pendulum, test::TruePendulumModel> vexp(c, test::TruePendulumModel{}, low, high, Pcg64(4),
                                                            dc.batch_size);
  vexp.model().add(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(1), 0, Eigen::VectorXd::Zero(3));
  Eigen::RowVectorXf y(16);
  {
    test::NoMallocScope guard;
    acc.sample_minibatch(real, rng, batch);
    vexp.expand_targets(agent, batch, y);
    agent.update(batch, y);
  }
  EXPECT_TRUE(y.allFinite());
  EXPECT_EQ(acc.stats().fits, 2u);
  EXPECT_GT(imagined, 0u);
  EXPECT_EQ(imagined, acc.stats().imaginary_samples);
}

// The guard must be live in this build, or the test above proves nothing.
TEST(RLModelNoMalloc, GuardFires) { PGGPM_EXPECT_MALLOC_GUARD_FIRES(); }

}  // namespace
}  // namespace pggpm::rl::model
