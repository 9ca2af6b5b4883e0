// SPDX-License-Identifier: MIT
// step() and the model-rollout hooks allocate nothing: they run under Eigen's runtime
// malloc guard.
#include "no_malloc.hpp"  // first: the guard, live in Release too

#include "pggpm/envs/mountain_car.hpp"

#include <gtest/gtest.h>

namespace {

using pggpm::envs::MountainCarActionDtype;
using pggpm::envs::MountainCarContinuous;

TEST(MountainCarNoMalloc, StepAndHooksAllocateNothing) {
  for (auto dtype : {MountainCarActionDtype::kFloat64, MountainCarActionDtype::kFloat32}) {
    MountainCarContinuous env(dtype);
    env.reset(3);
    MountainCarContinuous::Action a;
    double total = 0.0;
    int terminal = 0;
    {
      pggpm::test::NoMallocScope guard;
      for (int t = 0; t < 1200; ++t) {
        a(0) = env.observation()(1) >= 0 ? 1.5 : -1.5;  // pumps to the goal, out of bounds
        const MountainCarContinuous::Observation before = env.observation();
        const MountainCarContinuous::Result r = env.step(a);
        total += r.reward + MountainCarContinuous::transition_reward(before, a, r.observation);
        terminal += MountainCarContinuous::terminal_observation(r.observation) ? 1 : 0;
        MountainCarContinuous::Observation predicted = r.observation * 1.5;
        MountainCarContinuous::project_observation(predicted);
        total += predicted.sum();
        if (r.terminated) env.set_state(-0.5, 0.0);
      }
    }
    EXPECT_GE(terminal, 1);
    EXPECT_TRUE(std::isfinite(total));
  }
}

// The guard must be live in this build, or the test above proves nothing.
TEST(MountainCarNoMalloc, GuardFires) { PGGPM_EXPECT_MALLOC_GUARD_FIRES(); }

}  // namespace
