// SPDX-License-Identifier: MIT
// Pendulum unit tests. Expected values come from gymnasium 1.4.0 (values it printed, and
// pendulum.py's docstring) or from mathematical identities; the recorded trajectories,
// seeding and save/load are tested through the shared harness in test_pendulum_replay.cpp.
#include "pggpm/envs/pendulum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "pggpm/envs/environment.hpp"
#include "pggpm/envs/step_result.hpp"

namespace {

using pggpm::envs::Pendulum;
using pggpm::envs::PendulumResetOptions;
constexpr double kPi = 3.14159265358979323846;

Pendulum::Action action(double u) {
  Pendulum::Action a;
  a(0) = u;
  return a;
}

// ----------------------------------------------------------------------------------------
// The contract.
struct NotAnEnvironment {
  static constexpr int kObservationDim = 3;
};
static_assert(pggpm::envs::is_environment_v<Pendulum>);
static_assert(pggpm::envs::is_model_rollout_environment_v<Pendulum>);
static_assert(!pggpm::envs::is_environment_v<NotAnEnvironment>);
static_assert(!pggpm::envs::is_environment_v<int>);
static_assert(Pendulum::kObservationDim == 3 && Pendulum::kActionDim == 1 && Pendulum::kMaxEpisodeSteps == 200);

TEST(Pendulum, ActionBoundsAreGymnasiumsBox) {
  const Pendulum env;
  EXPECT_EQ(env.action_low()(0), -2.0);
  EXPECT_EQ(env.action_high()(0), 2.0);
}

TEST(Pendulum, StepResultDoneIsTerminatedOrTruncated) {
  pggpm::envs::StepResult<Pendulum::Observation> r{Pendulum::Observation::Zero(), -1.0, false, false};
  EXPECT_FALSE(r.done());
  r.truncated = true;
  EXPECT_TRUE(r.done());
  r.truncated = false;
  r.terminated = true;
  EXPECT_TRUE(r.done());
}

// ----------------------------------------------------------------------------------------
// Seeding. Seeded resets against gymnasium's recorded ones, and the generator's stream
// (unseeded, re-seeded, untouched by steps): test_pendulum_replay.cpp.
TEST(Pendulum, DocstringResetOfSeed123) {
  Pendulum env;
  const Pendulum::Observation obs = env.reset(123);
  EXPECT_EQ(obs(0), static_cast<double>(0.4123625f));
  EXPECT_EQ(obs(1), static_cast<double>(0.91101986f));
  EXPECT_EQ(obs(2), static_cast<double>(-0.89235795f));
  EXPECT_NEAR(env.state()(0), 1.14575055, 5e-9);
  EXPECT_NEAR(env.state()(1), -0.89235796, 5e-9);
}

// ----------------------------------------------------------------------------------------
// Dynamics (a deterministic trajectory printed by gymnasium 1.4.0; float32 actions there, all exactly
// representable, so only the 0.001·u² term differs, by < 3e-10).
TEST(Pendulum, TrajectoryFromTheTopMatchesGymnasium) {
  Pendulum env;
  env.set_state(kPi, 0.0);
  const double actions[5] = {2.0, -2.0, 0.5, 3.0, -3.0};
  const double rewards[5] = {-9.8736044012793478, -9.7885816216716499, -9.7793618780105138, -9.766836569756741,
                             -9.6721453505772104};
  const double theta[5] = {3.15659265, 3.15603017, 3.15867631, 3.17568183, 3.17640926};
  const double theta_dot[5] = {0.3, -0.01124958, 0.05292266, 0.34011054, 0.01454861};
  for (int k = 0; k < 5; ++k) {
    const auto r = env.step(action(actions[k]));
    EXPECT_NEAR(r.reward, rewards[k], 1e-9) << k;
    EXPECT_NEAR(env.state()(0), theta[k], 5e-9) << k;
    EXPECT_NEAR(env.state()(1), theta_dot[k], 5e-9) << k;
    EXPECT_FALSE(r.terminated);
    EXPECT_FALSE(r.truncated);
  }
}

TEST(Pendulum, VelocityIsClippedAndTheClippedVelocityMovesTheAngle) {
  Pendulum env;
  env.set_state(kPi / 2, 7.9);
  const auto r = env.step(action(2.0));
  EXPECT_EQ(env.state()(1), 8.0);
  EXPECT_EQ(env.state()(0), kPi / 2 + 8.0 * 0.05);
  EXPECT_NEAR(env.state()(0), 1.97079633, 5e-9);
  EXPECT_NEAR(r.reward, -8.71240110046233, 1e-9);
  env.set_state(-kPi / 2, -7.9);
  env.step(action(-2.0));
  EXPECT_EQ(env.state()(1), -8.0);
}

TEST(Pendulum, RewardUsesThePreStepStateAndTheClippedTorque) {
  Pendulum env;
  env.set_state(0.0, 0.0);
  const auto r = env.step(action(100.0));  // clipped to 2: cost 0.001 * 4
  EXPECT_EQ(r.reward, -(0.001 * 4.0));
  EXPECT_EQ(env.state()(1), 3.0 * 2.0 * 0.05);
  env.set_state(0.0, 0.0);
  const auto s = env.step(action(-1e300));
  EXPECT_EQ(s.reward, -(0.001 * 4.0));
  EXPECT_EQ(env.state()(1), -(3.0 * 2.0 * 0.05));
}

TEST(Pendulum, ObservationIsFloat32RoundedCosSinThetaDot) {
  Pendulum env;
  env.set_state(100.0, 0.1);
  const Pendulum::Observation obs = env.observation();
  EXPECT_EQ(obs(0), static_cast<double>(static_cast<float>(std::cos(100.0))));
  EXPECT_EQ(obs(1), static_cast<double>(static_cast<float>(std::sin(100.0))));
  EXPECT_EQ(obs(2), static_cast<double>(0.1f));
  EXPECT_NE(obs(2), 0.1);            // really float32, not the double
  EXPECT_EQ(env.state()(0), 100.0);  // never wrapped
}

TEST(Pendulum, GravityIsConfigurable) {
  Pendulum moon(1.62), earth;
  EXPECT_EQ(moon.gravity(), 1.62);
  EXPECT_EQ(earth.gravity(), 10.0);
  moon.set_state(kPi / 2, 0.0);
  moon.step(action(0.0));
  // θ̇' = (3g/2 · sin(π/2)) · dt
  EXPECT_NEAR(moon.state()(1), 1.5 * 1.62 * 0.05, 1e-15);
  Pendulum none(0.0);
  none.set_state(1.0, 0.0);
  none.step(action(0.0));
  EXPECT_EQ(none.state(), Eigen::Vector2d(1.0, 0.0));
}

TEST(Pendulum, AngleNormalizeUsesTheFlooredModulo) {
  EXPECT_EQ(Pendulum::angle_normalize(kPi), -kPi);  // [−π, π): π maps to −π
  EXPECT_EQ(Pendulum::angle_normalize(-kPi), -kPi);
  EXPECT_EQ(Pendulum::angle_normalize(0.0), 0.0);
  EXPECT_NEAR(Pendulum::angle_normalize(-4.0), 2 * kPi - 4.0, 1e-15);  // std::fmod would give −4 + 0
  EXPECT_NEAR(Pendulum::angle_normalize(4.0), 4.0 - 2 * kPi, 1e-15);
  for (double x = -50.0; x <= 50.0; x += 0.173) {
    const double y = Pendulum::angle_normalize(x);
    EXPECT_GE(y, -kPi) << x;
    EXPECT_LT(y, kPi) << x;
    const double turns = (x - y) / (2 * kPi);
    EXPECT_NEAR(turns, std::round(turns), 1e-12) << x;
  }
}

// ----------------------------------------------------------------------------------------
// Bad input (non-finite actions: the shared suite in test_pendulum_replay.cpp).
TEST(Pendulum, StepBeforeResetIsRejected) {
  Pendulum env;
  EXPECT_THROW(env.step(action(0.0)), pggpm::Error);
  env.set_state(0.5, 0.0);
  EXPECT_NO_THROW(env.step(action(0.0)));
}

TEST(Pendulum, ResetOptionsFollowGymnasium) {
  Pendulum env;
  PendulumResetOptions options;
  options.x_init = 0.0;
  options.y_init = 0.0;
  const Pendulum::Observation obs = env.reset(3, options);
  EXPECT_EQ(env.state(), Eigen::Vector2d(0.0, 0.0));
  EXPECT_EQ(obs(0), 1.0);
  options = {};
  options.y_init = 8.0;  // x_init keeps its default π
  env.reset(0, options);
  EXPECT_EQ(env.state()(0), 0.86055566142468631);
  EXPECT_EQ(env.state()(1), -0.46042657247225938 * 8.0);
}

TEST(Pendulum, BadResetOptionsAreRejectedAndChangeNothing) {
  Pendulum env;
  env.reset(9);
  env.step(action(1.0));
  const Eigen::Vector2d state = env.state();
  const pggpm::Pcg64 rng = env.rng();
  for (double bad : {-1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(), 1e308}) {
    PendulumResetOptions x, y;
    x.x_init = bad;
    y.y_init = bad;
    EXPECT_THROW(env.reset(1, x), pggpm::Error) << bad;
    EXPECT_THROW(env.reset(std::nullopt, y), pggpm::Error) << bad;
    EXPECT_EQ(env.state(), state);
    EXPECT_EQ(env.elapsed_steps(), 1);
    EXPECT_TRUE(env.rng() == rng);
  }
}

TEST(Pendulum, SetStateStartsAnEpisodeAndLeavesTheGeneratorAlone) {
  Pendulum a, b;
  a.reset(11);
  b.reset(11);
  for (int t = 0; t < 10; ++t) a.step(action(0.5));
  a.set_state(-40.0, 9.5);  // not clipped: gymnasium does not clip a set state
  EXPECT_EQ(a.state(), Eigen::Vector2d(-40.0, 9.5));
  EXPECT_EQ(a.elapsed_steps(), 0);
  a.reset();
  b.reset();
  EXPECT_EQ(a.state(), b.state());
  EXPECT_THROW(a.set_state(std::nan(""), 0.0), pggpm::Error);
  EXPECT_THROW(a.set_state(0.0, INFINITY), pggpm::Error);
}

// ----------------------------------------------------------------------------------------
// Hooks for model rollouts.
TEST(Pendulum, RewardHookAgreesWithStep) {
  Pendulum env;
  pggpm::Pcg64 rng(77);
  for (int i = 0; i < 2000; ++i) {
    if (i % 200 == 0) env.reset(static_cast<std::uint64_t>(i));
    const Pendulum::Observation before = env.observation();
    const Pendulum::Action a = action(rng.uniform(-4.0, 4.0));
    const double r = env.step(a).reward;
    // float32-rounded observation: |Δθ| ≲ 1e-7, |Δθ̇| ≲ 5e-7.
    EXPECT_NEAR(Pendulum::reward(before, a), r, 2e-5) << i;
  }
}

TEST(Pendulum, RewardHookKnownValues) {
  EXPECT_EQ(Pendulum::reward(Pendulum::Observation(1.0, 0.0, 0.0), action(0.0)), 0.0);
  EXPECT_DOUBLE_EQ(Pendulum::reward(Pendulum::Observation(-1.0, 0.0, 0.0), action(0.0)), -kPi * kPi);
  EXPECT_DOUBLE_EQ(Pendulum::reward(Pendulum::Observation(0.0, 1.0, 8.0), action(-9.0)),
                   -(kPi * kPi / 4 + 0.1 * 64 + 0.001 * 4));
  // Maximal cost from the docstring: π² + 0.1·8² + 0.001·2² = 16.2736044.
  EXPECT_NEAR(Pendulum::reward(Pendulum::Observation(-1.0, 0.0, 8.0), action(2.0)), -16.2736044, 1e-7);
}

TEST(Pendulum, ProjectObservation) {
  Pendulum::Observation o(3.0, 4.0, 9.0);
  Pendulum::project_observation(o);
  EXPECT_NEAR(o(0), 0.6, 1e-15);
  EXPECT_NEAR(o(1), 0.8, 1e-15);
  EXPECT_EQ(o(2), 8.0);
  o = Pendulum::Observation(0.0, 0.0, -10.0);
  Pendulum::project_observation(o);
  EXPECT_EQ(o, Pendulum::Observation(1.0, 0.0, -8.0));
  o = Pendulum::Observation(-0.2, 0.1, 3.0);
  Pendulum::project_observation(o);
  EXPECT_NEAR(o.head<2>().norm(), 1.0, 1e-15);
  EXPECT_NEAR(std::atan2(o(1), o(0)), std::atan2(0.1, -0.2), 1e-15);
  EXPECT_EQ(o(2), 3.0);
  // Works on a column of a larger matrix (Eigen::Ref).
  Eigen::Matrix<double, 3, 2> batch;
  batch << 2.0, 0.5, 0.0, 0.5, 20.0, -20.0;
  Pendulum::project_observation(batch.col(1));
  EXPECT_NEAR(batch.col(1).head<2>().norm(), 1.0, 1e-15);
  EXPECT_EQ(batch(2, 1), -8.0);
  EXPECT_EQ(batch(0, 0), 2.0);
}

// ----------------------------------------------------------------------------------------
// Checkpoints.
TEST(Pendulum, LoadRejectsAMismatchedGravity) {
  Pendulum env(9.81);
  env.reset(1);
  pggpm::io::BinaryWriter w("PEND", 1);
  env.save(w);
  const std::string record = w.finish();
  Pendulum other;  // g = 10
  const Eigen::Vector2d before = other.state();
  pggpm::io::BinaryReader r(record, "PEND", 1, "pendulum checkpoint");
  try {
    other.load(r);
    ADD_FAILURE() << "accepted a checkpoint with another g";
  } catch (const pggpm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("g = 9.81"), std::string::npos) << e.what();
  }
  EXPECT_EQ(other.state(), before);
}

}  // namespace
