// SPDX-License-Identifier: MIT
// rl::mountain_car_config() and the model part on the mountain car: the preset is what it
// documents, and a shrunk PGGPM run scores its imagined transitions with the known
// transition reward, marks one terminal exactly when its s' is the goal, keeps imagined
// observations in the observation box and is a pure function of its seed.
#include <gtest/gtest.h>

#include <cmath>

#include "pggpm/envs/mountain_car.hpp"
#include "pggpm/rl/presets.hpp"
#include "pggpm/rl/training_loop.hpp"

namespace pggpm::rl {
namespace {

using envs::MountainCarContinuous;
using Loop = TrainingLoop<MountainCarContinuous>;

TEST(MountainCarPreset, IsTheDocumentedStartingConfiguration) {
  const LoopConfig c = mountain_car_config();
  EXPECT_NO_THROW(c.validate());
  EXPECT_EQ(MountainCarContinuous::kMaxEpisodeSteps, 999);
  EXPECT_EQ(MountainCarContinuous::kActionDim, 1);
  EXPECT_TRUE(c.augmentation.rollout.known_reward);
  EXPECT_EQ(c.training.eval_interval_steps, 1000);
  EXPECT_EQ(c.training.eval_episodes, 20);
  EXPECT_EQ(kMountainCarThreshold, 90.0);  // gymnasium's registered reward_threshold
  EXPECT_EQ(c.training.noise, NoiseType::kOrnsteinUhlenbeck);
  EXPECT_EQ(c.training.noise_sigma, 0.5);
  EXPECT_EQ(c.agent.gamma, 0.99);
  EXPECT_EQ(c.training.warmup_steps, 999);
  EXPECT_EQ(c.augmentation.model_buffer_size, 999);
  EXPECT_EQ(c.model.input_low.size(), MountainCarContinuous::kObservationDim + MountainCarContinuous::kActionDim);
}

/// The preset shrunk to seconds: tiny networks, a short warm-up, small GP budgets, fits
/// every 100 steps, long imagined branches so that some reach the goal.
LoopConfig small_config() {
  LoopConfig c = mountain_car_config();
  c.agent.actor_hidden = {16};
  c.agent.critic_hidden = {16};
  c.agent.batch_size = 16;
  c.training.warmup_steps = 100;
  c.training.model_updates_per_step = 2;
  c.training.eval_episodes = 1;
  c.training.eval_interval_steps = 0;
  c.training.replay_capacity = 5000;
  c.augmentation.model_buffer_size = 100;
  c.augmentation.rollout_batch = 8;
  c.augmentation.rollout.horizon = 10;
  c.augmentation.imaginary_capacity = 20000;
  c.model.transition.budget = 60;
  c.model.reward.budget = 60;
  c.model.hyperparameter_subset = 60;
  return c;
}

TEST(MountainCarTraining, ImaginedTransitionsUseTheKnownRewardTheGoalAndTheBox) {
  const LoopConfig c = small_config();
  Loop a(MountainCarContinuous(), MountainCarContinuous(), c, 3),
      b(MountainCarContinuous(), MountainCarContinuous(), c, 3);
  EpisodeRecord ra, rb;
  while (a.env_steps() < 1500) {
    ra = a.run_episode();
    rb = b.run_episode();
    ASSERT_EQ(ra.train_return, rb.train_return);
    ASSERT_EQ(ra.evaluation.mean, rb.evaluation.mean);
  }
  EXPECT_EQ(a.agent().save(), b.agent().save());
  ASSERT_NE(a.augmentation(), nullptr);
  EXPECT_GE(ra.model_fits, 2u);
  const ReplayBuffer<float>& imagined = a.augmentation()->imaginary_replay();
  ASSERT_GT(imagined.size(), 0);
  const double lo = static_cast<float>(MountainCarContinuous::kMinPosition);
  const double hi = static_cast<float>(MountainCarContinuous::kMaxPosition);
  const double vmax = static_cast<float>(MountainCarContinuous::kMaxSpeed);
  for (Eigen::Index i = 0; i < imagined.size(); ++i) {
    MountainCarContinuous::Observation s, next;
    MountainCarContinuous::Action u;
    for (int k = 0; k < MountainCarContinuous::kObservationDim; ++k) {
      s[k] = imagined.observation(i)[k];
      next[k] = imagined.next_observation(i)[k];
    }
    u[0] = imagined.action(i)[0];
    ASSERT_EQ(imagined.reward(i), static_cast<float>(MountainCarContinuous::transition_reward(s, u, next))) << i;
    ASSERT_EQ(imagined.terminated(i), MountainCarContinuous::terminal_observation(next)) << i;
    ASSERT_TRUE(next[0] >= lo && next[0] <= hi && std::fabs(next[1]) <= vmax) << i;
  }
}

}  // namespace
}  // namespace pggpm::rl
