// SPDX-License-Identifier: MIT
// The training loop and the model part on the lander, which has no known reward: PGGPM
// runs with the learned reward and learned kernels, its imagined transitions are
// projected (contact flags 0 or 1), a branch that leaves the screen is stored as
// terminal, and a run is a pure function of its seed.
#include <gtest/gtest.h>

#include <cmath>

#include "pggpm/envs/lunar_lander.hpp"
#include "pggpm/rl/presets.hpp"
#include "pggpm/rl/training_loop.hpp"

namespace pggpm::rl {
namespace {

using envs::LunarLander;
using Loop = TrainingLoop<LunarLander>;

/// rl::lunar_lander_config() shrunk to a few seconds: tiny networks, a short warm-up,
/// small GP budgets, fits every 100 steps.
LoopConfig small_lander_config() {
  LoopConfig c = lunar_lander_config();
  c.agent.actor_hidden = {16};
  c.agent.critic_hidden = {16};
  c.agent.batch_size = 16;
  c.training.warmup_steps = 100;
  c.training.eval_episodes = 1;
  c.training.eval_interval_steps = 0;
  c.training.replay_capacity = 5000;
  c.augmentation.model_buffer_size = 100;
  c.augmentation.rollout_batch = 8;
  c.augmentation.imaginary_capacity = 5000;
  c.model.transition.budget = 60;
  c.model.reward.budget = 60;
  c.model.hyperparameter_subset = 60;
  return c;
}

TEST(LunarLanderTraining, KnownRewardIsTheTransitionRewardOfTheImaginedTransitions) {
  LoopConfig c = small_lander_config();
  EXPECT_FALSE(c.augmentation.rollout.known_reward);  // the preset learns the reward
  c.augmentation.rollout.known_reward = true;         // LunarLander::transition_reward
  Loop loop(LunarLander(), LunarLander(), c, 2);
  while (loop.env_steps() < 400) loop.run_episode();
  const ReplayBuffer<float>& imagined = loop.augmentation()->imaginary_replay();
  ASSERT_GT(imagined.size(), 0);
  for (Eigen::Index i = 0; i < imagined.size(); ++i) {
    LunarLander::Observation s, next;
    LunarLander::Action a;
    for (int k = 0; k < LunarLander::kObservationDim; ++k) {
      s[k] = imagined.observation(i)[k];
      next[k] = imagined.next_observation(i)[k];
    }
    for (int k = 0; k < LunarLander::kActionDim; ++k) a[k] = imagined.action(i)[k];
    ASSERT_EQ(imagined.reward(i), static_cast<float>(LunarLander::transition_reward(s, a, next))) << i;
  }
}

TEST(LunarLanderTraining, PGGPMImaginesValidObservationsAndIsDeterministic) {
  const LoopConfig c = small_lander_config();
  Loop a(LunarLander(), LunarLander(), c, 5), b(LunarLander(), LunarLander(), c, 5);
  EpisodeRecord ra, rb;
  while (a.env_steps() < 600) {
    ra = a.run_episode();
    rb = b.run_episode();
    ASSERT_EQ(ra.train_return, rb.train_return);
    ASSERT_EQ(ra.evaluation.mean, rb.evaluation.mean);
  }
  ASSERT_NE(a.augmentation(), nullptr);
  EXPECT_GE(ra.model_fits, 2u);
  EXPECT_GT(ra.imaginary_samples, 0u);
  EXPECT_TRUE(std::isfinite(ra.model_reward_mse));
  EXPECT_GT(ra.transition_basis, 0);
  EXPECT_EQ(a.agent().save(), b.agent().save());
  // Imagined next observations are projected (contacts 0 or 1), terminal exactly off the screen.
  const ReplayBuffer<float>& imagined = a.augmentation()->imaginary_replay();
  ASSERT_GT(imagined.size(), 0);
  for (Eigen::Index i = 0; i < imagined.size(); ++i) {
    const auto next = imagined.next_observation(i);
    ASSERT_TRUE(next[6] == 0.0f || next[6] == 1.0f) << i;
    ASSERT_TRUE(next[7] == 0.0f || next[7] == 1.0f) << i;
    LunarLander::Observation o;
    for (int k = 0; k < LunarLander::kObservationDim; ++k) o[k] = next[k];
    EXPECT_EQ(imagined.terminated(i), LunarLander::terminal_observation(o)) << i;
  }
}

}  // namespace
}  // namespace pggpm::rl
