// SPDX-License-Identifier: MIT
// step(), observation(), reward() and project_observation() allocate nothing: they run
// under Eigen's runtime malloc guard.
#include "no_malloc.hpp"  // first: the guard, live in Release too

#include "pggpm/envs/pendulum.hpp"

#include <gtest/gtest.h>

namespace {

using pggpm::envs::Pendulum;

TEST(PendulumNoMalloc, HotPathsAllocateNothing) {
  Pendulum env;
  env.reset(3);
  Pendulum::Action a;
  double total = 0.0;
  {
    pggpm::test::NoMallocScope guard;
    for (int t = 0; t < 300; ++t) {
      a(0) = (t % 7) - 3.0;
      const Pendulum::Observation before = env.observation();
      const Pendulum::Result r = env.step(a);
      total += r.reward + Pendulum::reward(before, a);
      Pendulum::Observation predicted = r.observation * 1.5;
      Pendulum::project_observation(predicted);
      total += predicted.sum();
    }
  }
  EXPECT_EQ(env.elapsed_steps(), 300);
  EXPECT_TRUE(std::isfinite(total));
}

// The guard must be live in this build, or the test above proves nothing.
TEST(PendulumNoMalloc, GuardFires) { PGGPM_EXPECT_MALLOC_GUARD_FIRES(); }

}  // namespace
