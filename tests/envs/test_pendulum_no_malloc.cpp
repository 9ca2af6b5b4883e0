// step(), observation(), reward() and project_observation() allocate nothing: Eigen's
// runtime malloc guard reports any heap allocation through Eigen while disabled. Eigen
// reports it through eigen_assert, which NDEBUG turns off, so this test defines its own
// (throwing) eigen_assert to keep the guard on in release builds.
#include <stdexcept>
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x) \
  do {                  \
    if (!(x)) throw std::runtime_error("Eigen assertion failed: " #x); \
  } while (false)
#include "pggpm/envs/pendulum.hpp"

#include <gtest/gtest.h>

namespace {

using pggpm::envs::Pendulum;

TEST(PendulumNoMalloc, HotPathsAllocateNothing) {
  Pendulum env;
  env.reset(3);
  Pendulum::Action a;
  double total = 0.0;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int t = 0; t < 300; ++t) {
    a(0) = (t % 7) - 3.0;
    const Pendulum::Observation before = env.observation();
    const Pendulum::Result r = env.step(a);
    total += r.reward + Pendulum::reward(before, a);
    Pendulum::Observation predicted = r.observation * 1.5;
    Pendulum::project_observation(predicted);
    total += predicted.sum();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(env.elapsed_steps(), 300);
  EXPECT_TRUE(std::isfinite(total));
}

TEST(PendulumNoMalloc, GuardIsActiveInThisBuild) {
  // Proves the guard above can fail: a dynamic allocation through Eigen is refused.
  Eigen::internal::set_is_malloc_allowed(false);
  bool refused = false;
  try {
    Eigen::VectorXd v(16);
    v.setZero();
  } catch (const std::runtime_error&) {
    refused = true;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(refused);
}

}  // namespace
