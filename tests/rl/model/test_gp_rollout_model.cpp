// SPDX-License-Identifier: MIT
// GPRolloutModel: the paper's GP pair learns Pendulum through ModelAugmentation, rolls out
// accurately without allocating, and saves and loads with the component.
#include "no_malloc.hpp"  // first: the guard, live in Release too

#include "pggpm/rl/model/gp_rollout_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pggpm/envs/pendulum.hpp"
#include "pggpm/rl/model/augmentation.hpp"

namespace pggpm::rl {
namespace {

using envs::Pendulum;
using Model = GPRolloutModel<3, 1>;

struct Policy {
  void operator()(const Eigen::Ref<const Eigen::MatrixXd>& obs, Eigen::Ref<Eigen::MatrixXd> act) const {
    for (Eigen::Index j = 0; j < obs.cols(); ++j) act(0, j) = std::tanh(obs(1, j) - 0.3 * obs(2, j));
  }
};

Model make_model() {
  gp::TransitionRewardGPConfig c;
  c.target = gp::TransitionTarget::kDelta;
  // The GP defaults (σn² = 1e-4). With the transition σn² = 1e-6 the transition GP's
  // predictions became NaN after ~200 Pendulum samples (reported to the GP helper).
  return Model(c, 256);
}

static_assert(is_fittable_model_v<Model>, "GPRolloutModel must be a fittable model");

TEST(GPRolloutModel, LearnsPendulumThroughModelAugmentationAndRollsOutAccurately) {
  ModelAugmentationConfig c;
  c.model_buffer_size = 400;
  c.fit_at_episode_end = false;
  c.rollout_batch = 64;
  c.rollout.noise_sigma = 0.2;
  c.rollout.known_reward = false;  // the reward GP
  c.rollout.project = true;
  const Eigen::VectorXd low = Eigen::VectorXd::Constant(1, -2), high = Eigen::VectorXd::Constant(1, 2);
  ModelAugmentation<Pendulum, Model> acc(c, make_model(), low, high, Pcg64(1));
  ReplayBuffer<float> real(3, 1, 10000);
  Pendulum env;
  Pcg64 rng(2);
  Pendulum::Observation s = env.reset(0);
  for (int t = 0; t < 800; ++t) {  // two fits of 400 random-action transitions
    const Pendulum::Action a(rng.uniform(-2, 2));
    const auto r = env.step(a);
    real.add(s, a, r.reward, r.observation, false);
    acc.on_real_transition(s, a, r.reward, r.observation);
    s = r.done() ? env.reset() : r.observation;
  }
  ASSERT_EQ(acc.stats().fits, 2u);
  EXPECT_GT(acc.transition_basis_size(), 10);
  EXPECT_EQ(acc.model().transition().size(), acc.transition_basis_size());
  EXPECT_EQ(acc.model().reward().size(), acc.reward_basis_size());
  EXPECT_GT(acc.reward_basis_size(), 10);
  // The second fit's held-out error (the model of 400 samples on 400 new ones).
  EXPECT_LT(acc.stats().holdout_observation_mse, 1e-2);
  EXPECT_LT(acc.stats().holdout_reward_mse, 1.0);

  std::uint64_t n = 0;
  {
    test::NoMallocScope guard;
    n = acc.rollout_now(Policy{}, real);
  }
  ASSERT_EQ(n, 64u);
  // Each imagined transition against the true Pendulum step from the same (s, a).
  double se = 0, re = 0;
  for (Eigen::Index i = 0; i < acc.imaginary_replay().size(); ++i) {
    const Eigen::Vector3d si = acc.imaginary_replay().observation(i).cast<double>();
    Pendulum p;
    p.set_state(std::atan2(si[1], si[0]), si[2]);
    const auto step = p.step(Pendulum::Action(static_cast<double>(acc.imaginary_replay().action(i)[0])));
    for (int k = 0; k < 3; ++k) {
      const double d = acc.imaginary_replay().next_observation(i)[k] - step.observation[k];
      se += d * d;
    }
    const double dr = acc.imaginary_replay().reward(i) - step.reward;
    re += dr * dr;
  }
  const double obs_mse = se / (3.0 * 64), rew_mse = re / 64;
  // Reference scale: the mean square one-step change of the observation is ~0.05.
  EXPECT_LT(obs_mse, 1e-2) << obs_mse;
  EXPECT_LT(rew_mse, 1.0) << rew_mse;

  // save/load of the whole component with the GP model.
  ModelAugmentation<Pendulum, Model> copy(c, make_model(), low, high, Pcg64(9));
  copy.load(acc.save());
  EXPECT_EQ(copy.save(), acc.save());
  EXPECT_EQ(copy.transition_basis_size(), acc.transition_basis_size());
}

// The guard must be live in this build, or the rollout check above proves nothing.
TEST(GPRolloutModel, GuardFires) { PGGPM_EXPECT_MALLOC_GUARD_FIRES(); }

}  // namespace
}  // namespace pggpm::rl
