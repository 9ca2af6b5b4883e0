// SPDX-License-Identifier: MIT
// act(), update(), replay sampling and noise allocate nothing (Eigen's malloc guard).
#include "no_malloc.hpp"  // first: the guard, live in Release too

#include <gtest/gtest.h>

#include "pggpm/rl/ddpg.hpp"
#include "pggpm/rl/noise.hpp"
#include "pggpm/rl/replay_buffer.hpp"

namespace pggpm::rl {
namespace {

// td3: the agent with TD3's options (twin critics, target smoothing, delayed actor).
template <class Scalar>
void run(int batch_size, bool td3 = false) {
  Pcg64 rng(1);
  DDPGConfig config = td3 ? td3_config(DDPGConfig{}) : DDPGConfig{};
  config.batch_size = batch_size;
  DDPG<Scalar> agent(3, Eigen::VectorXd::Constant(1, -2), Eigen::VectorXd::Constant(1, 2), config, rng);
  ReplayBuffer<Scalar> replay(3, 1, 1000);
  for (int k = 0; k < 300; ++k)
    replay.add(Eigen::Vector3d(std::cos(k), std::sin(k), 0.01 * k), Eigen::Matrix<double, 1, 1>(std::sin(3.0 * k)),
               -0.1 * k, Eigen::Vector3d(std::cos(k + 1), std::sin(k + 1), 0.01 * k), false);
  ReplayBatch<Scalar> batch(3, 1, batch_size);
  GaussianNoise gaussian(Eigen::VectorXd::Constant(1, 0.2));
  OrnsteinUhlenbeckNoise ou(Eigen::VectorXd::Constant(1, 0.2));
  Eigen::Vector3d s(1, 0, 0);
  Eigen::Matrix<double, 1, 1> a, n;
  {
    test::NoMallocScope guard;
    for (int rep = 0; rep < 3; ++rep) {
      replay.add(s, a.setZero(), -1.0, s, false);
      sample_mixed<Scalar>(replay, nullptr, 0.0, rng, batch);
      agent.update(batch);
      agent.act(s, a);
      gaussian.sample(rng, n);
      ou.sample(rng, n);
    }
  }
  EXPECT_TRUE(std::isfinite(a[0]));
  EXPECT_EQ(agent.updates(), 3u);
}

TEST(NoMalloc, DDPGFloat64) { run<float>(64); }
TEST(NoMalloc, DDPGFloat256) { run<float>(256); }
TEST(NoMalloc, DDPGDouble64) { run<double>(64); }
TEST(NoMalloc, TD3Float256) { run<float>(256, true); }
TEST(NoMalloc, TD3Double64) { run<double>(64, true); }

// The guard must be live in this build, or the tests above prove nothing.
TEST(NoMalloc, GuardFires) { PGGPM_EXPECT_MALLOC_GUARD_FIRES(); }

}  // namespace
}  // namespace pggpm::rl
