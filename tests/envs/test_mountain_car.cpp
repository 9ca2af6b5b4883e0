// SPDX-License-Identifier: MIT
// MountainCarContinuous unit tests on seeds, states and actions no fixture has. Expected
// values come from gymnasium 1.4.0 (its docstring's reset, values it printed), from hand
// computations, or from an independent long-double transcription of the equations
// (ReferenceStep below, written from continuous_mountain_car.py's documented dynamics,
// not from the port); the recorded episodes are replayed in test_mountain_car_replay.cpp,
// with the seeding and checkpoint tests every gymnasium-exact environment shares.
#include "pggpm/envs/mountain_car.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "pggpm/envs/environment.hpp"

namespace {

using pggpm::envs::MountainCarActionDtype;
using pggpm::envs::MountainCarContinuous;
using pggpm::envs::MountainCarResetOptions;
using Obs = MountainCarContinuous::Observation;

MountainCarContinuous::Action action(double u) { return MountainCarContinuous::Action::Constant(u); }
double f32(double x) { return static_cast<double>(static_cast<float>(x)); }

// ----------------------------------------------------------------------------------------
// The contract.
static_assert(pggpm::envs::is_environment_v<MountainCarContinuous>);
static_assert(MountainCarContinuous::kObservationDim == 2 && MountainCarContinuous::kActionDim == 1 &&
              MountainCarContinuous::kMaxEpisodeSteps == 999);
static_assert(pggpm::envs::has_transition_reward_v<MountainCarContinuous>);
static_assert(pggpm::envs::has_terminal_observation_v<MountainCarContinuous>);
static_assert(pggpm::envs::has_observation_projection_v<MountainCarContinuous>);
static_assert(!pggpm::envs::has_known_reward_v<MountainCarContinuous>);  // the +100 needs s'

TEST(MountainCar, ActionBoundsAreGymnasiumsBox) {
  const MountainCarContinuous env;
  EXPECT_EQ(env.action_low()(0), -1.0);
  EXPECT_EQ(env.action_high()(0), 1.0);
}

// ----------------------------------------------------------------------------------------
// Seeding and reset.
TEST(MountainCar, DocstringResetOfSeed123WithOptions) {
  // continuous_mountain_car.py's docstring: reset(seed=123, options={"low": -0.7, "high": -0.5})
  // gives array([-0.5635296, 0.], dtype=float32); gymnasium printed the state -0.5635296273503713.
  MountainCarContinuous env;
  MountainCarResetOptions options;
  options.low = -0.7;
  options.high = -0.5;
  const Obs obs = env.reset(123, options);
  EXPECT_EQ(obs(0), f32(-0.5635296));
  EXPECT_EQ(obs(1), 0.0);
  EXPECT_EQ(env.state()(0), -0.5635296273503713);
  EXPECT_FALSE(env.state_is_float32());  // reset's state is float64, as gymnasium's
}

TEST(MountainCar, ResetsOfUnrecordedSeedsLieInTheDefaultRange) {
  MountainCarContinuous env;
  for (std::uint64_t seed = 1000; seed < 1500; ++seed) {
    const Obs obs = env.reset(seed);
    EXPECT_GE(env.state()(0), -0.6) << seed;
    EXPECT_LT(env.state()(0), -0.4) << seed;
    EXPECT_EQ(env.state()(1), 0.0);
    EXPECT_EQ(obs(0), f32(env.state()(0)));
  }
}

TEST(MountainCar, EqualBoundsGiveThatPosition) {
  MountainCarContinuous env;
  MountainCarResetOptions options;
  options.low = -1.2;
  options.high = -1.2;
  env.reset(5, options);
  EXPECT_EQ(env.state()(0), -1.2);
  EXPECT_EQ(env.observation()(0), f32(-1.2));
}

TEST(MountainCar, BadResetOptionsAreRejectedAndChangeNothing) {
  MountainCarContinuous env;
  env.reset(9);
  env.step(action(0.5));
  const Eigen::Vector2d state = env.state();
  const pggpm::Pcg64 rng = env.rng();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const double cases[][2] = {{-0.4, -0.6}, {nan, -0.4}, {-0.6, nan}, {-inf, -0.4}, {-0.6, inf}, {-1e308, 1e308}};
  for (const auto& c : cases) {
    MountainCarResetOptions options;
    options.low = c[0];
    options.high = c[1];
    try {
      env.reset(1, options);
      ADD_FAILURE() << "accepted low " << c[0] << " high " << c[1];
    } catch (const pggpm::Error& e) {
      EXPECT_NE(std::string(e.what()).find("low <= high"), std::string::npos) << e.what();
    }
    EXPECT_EQ(env.state(), state);
    EXPECT_EQ(env.elapsed_steps(), 1);
    EXPECT_TRUE(env.rng() == rng);
  }
}

// ----------------------------------------------------------------------------------------
// Dynamics: values gymnasium 1.4.0 printed for env.unwrapped.state = float32 [...] and one
// float64 action.
TEST(MountainCar, TheForceIsClippedButTheCostUsesTheUnclippedAction) {
  MountainCarContinuous env;
  env.set_state(-0.5, 0.0);
  const auto clipped = env.step(action(5.0));
  EXPECT_EQ(clipped.observation(0), static_cast<double>(-0.4986768364906311f));
  EXPECT_EQ(clipped.observation(1), static_cast<double>(0.0013231569901108742f));
  EXPECT_EQ(clipped.reward, -(0.1 * 25.0));  // −0.1 · 5², not −0.1 · 1²
  env.set_state(-0.5, 0.0);
  const auto unit = env.step(action(1.0));
  EXPECT_EQ(unit.observation, clipped.observation);
  EXPECT_EQ(unit.reward, -0.1);
}

TEST(MountainCar, ReachingTheGoalTerminatesWithTheGoalReward) {
  MountainCarContinuous env;
  env.set_state(0.44, 0.02);
  const auto r = env.step(action(0.5));
  EXPECT_EQ(r.observation(0), static_cast<double>(0.4601295590400696f));
  EXPECT_EQ(r.observation(1), static_cast<double>(0.02012956142425537f));
  EXPECT_EQ(r.reward, 100.0 - 0.1 * 0.25);  // gymnasium: 99.975
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_TRUE(r.done());
}

TEST(MountainCar, TheGoalNeedsANonNegativeVelocity) {
  MountainCarContinuous env;
  env.set_state(0.5, -0.001);  // past the goal position, but rolling back
  const auto r = env.step(action(0.0));
  EXPECT_GE(r.observation(0), 0.45);
  EXPECT_LT(r.observation(1), 0.0);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.reward, 0.0);
  EXPECT_FALSE(std::signbit(r.reward));  // 0 − 0.1 · 0², a +0 as Python's
}

TEST(MountainCar, TheLeftWallStopsTheCar) {
  MountainCarContinuous env;
  env.set_state(-1.19, -0.05);
  const auto r = env.step(action(-1.0));
  EXPECT_EQ(r.observation(0), f32(-1.2));  // gymnasium printed (-1.2, 0.0), reward −0.1
  EXPECT_EQ(r.observation(1), 0.0);
  EXPECT_EQ(r.reward, -0.1);
  // At the wall with a positive velocity nothing is zeroed.
  env.set_state(-1.2, 0.0);
  const auto away = env.step(action(1.0));
  EXPECT_GT(away.observation(0), f32(-1.2));
  EXPECT_GT(away.observation(1), 0.0);
}

TEST(MountainCar, VelocityAndPositionAreClipped) {
  MountainCarContinuous env;
  env.set_state(-1.0, 0.068);  // +0.0015 + 0.0025·|cos(−3)| ≈ +0.004: past 0.07
  env.step(action(1.0));
  EXPECT_EQ(env.observation()(1), f32(0.07));
  EXPECT_EQ(env.observation()(0), f32(f32(-1.0) + f32(0.07)));  // float32 state + the Python 0.07, in float32
  env.set_state(0.59, 0.05);
  const auto r = env.step(action(1.0));
  EXPECT_EQ(r.observation(0), f32(0.6));
  EXPECT_TRUE(r.terminated);
}

TEST(MountainCar, SetStateRoundsToFloat32AndLeavesTheGeneratorAlone) {
  MountainCarContinuous a, b;
  a.reset(11);
  b.reset(11);
  a.set_state(0.1, 0.01);
  EXPECT_EQ(a.state(), Eigen::Vector2d(f32(0.1), f32(0.01)));
  EXPECT_TRUE(a.state_is_float32());
  EXPECT_EQ(a.elapsed_steps(), 0);
  a.reset();
  b.reset();
  EXPECT_EQ(a.state(), b.state());
  EXPECT_THROW(a.set_state(std::nan(""), 0.0), pggpm::Error);
  EXPECT_THROW(a.set_state(0.0, 1e39), pggpm::Error);  // not a float32
}

// ----------------------------------------------------------------------------------------
// An independent transcription: the documented dynamics in long double, one step from the
// environment's state. The port rounds some operations to float32 (NEP 50) and this does
// not, so states agree within a few float32 ulps, and the flags wherever the reference is
// not within that distance of a threshold.
struct ReferenceStep {
  long double position, velocity, reward;
  bool terminated;
};

ReferenceStep reference_step(long double position, long double velocity, long double a) {
  const long double force = a < -1 ? -1 : (a > 1 ? 1 : a);
  velocity += force * 0.0015L - 0.0025L * std::cos(3 * position);
  velocity = velocity > 0.07L ? 0.07L : (velocity < -0.07L ? -0.07L : velocity);
  position += velocity;
  position = position > 0.6L ? 0.6L : (position < -1.2L ? -1.2L : position);
  if (position == -1.2L && velocity < 0) velocity = 0;
  const bool terminated = position >= 0.45L && velocity >= 0;
  return {position, velocity, (terminated ? 100.0L : 0.0L) - 0.1L * a * a, terminated};
}

void expect_steps_follow_the_reference(MountainCarActionDtype dtype, double action_bound) {
  MountainCarContinuous env(dtype);
  pggpm::Pcg64 rng(4242);
  int steps = 0, terminations = 0, walls = 0, flags_checked = 0;
  for (std::uint64_t seed = 5000; seed < 5040; ++seed) {
    env.reset(seed);
    for (int t = 0; t < 400; ++t) {
      const Eigen::Vector2d s = env.state();
      // Half the episodes pump energy (push along the velocity) to reach the goal and the wall.
      double u = rng.uniform(-action_bound, action_bound);
      if (seed % 2 == 0) u += s(1) >= 0 ? 1.0 : -1.0;
      const long double a = dtype == MountainCarActionDtype::kFloat32 ? static_cast<float>(u) : u;
      const ReferenceStep ref = reference_step(s(0), s(1), a);
      const auto r = env.step(action(u));
      ++steps;
      const std::string where = "seed " + std::to_string(seed) + " t " + std::to_string(t);
      EXPECT_NEAR(static_cast<double>(ref.position), env.state()(0), 2e-7) << where;
      EXPECT_NEAR(static_cast<double>(ref.velocity), env.state()(1), 2e-8) << where;
      const bool near_threshold = std::fabs(ref.position - 0.45L) < 1e-6L || std::fabs(ref.velocity) < 1e-7L;
      if (!near_threshold) {
        EXPECT_EQ(r.terminated, ref.terminated) << where;
        EXPECT_NEAR(r.reward, static_cast<double>(ref.reward), 1e-12) << where;
        ++flags_checked;
      }
      EXPECT_EQ(r.truncated, false);
      walls += env.observation()(0) == f32(-1.2) ? 1 : 0;
      if (r.terminated) {
        ++terminations;
        break;
      }
    }
  }
  EXPECT_GE(steps, 4000);
  EXPECT_GE(terminations, 10);  // the pumping episodes reach the goal
  EXPECT_GE(walls, 1);
  EXPECT_GE(flags_checked, steps - 20);
}

TEST(MountainCar, FollowsTheLongDoubleEquationsWithFloat64Actions) {
  expect_steps_follow_the_reference(MountainCarActionDtype::kFloat64, 1.0);
}
TEST(MountainCar, FollowsTheLongDoubleEquationsWithOutOfBoundActions) {
  expect_steps_follow_the_reference(MountainCarActionDtype::kFloat64, 3.0);
}
TEST(MountainCar, FollowsTheLongDoubleEquationsWithFloat32Actions) {
  expect_steps_follow_the_reference(MountainCarActionDtype::kFloat32, 2.0);
}

// ----------------------------------------------------------------------------------------
// Bad input (non-finite actions: the shared suite in test_mountain_car_replay.cpp).
TEST(MountainCar, ActionsGymnasiumCannotTakeAreRejectedAndTheStateIsUntouched) {
  MountainCarContinuous f64;
  f64.reset(3);
  f64.step(action(0.2));
  const Eigen::Vector2d before = f64.state();
  // Python's math.pow(1e200, 2) raises OverflowError; 1e150² = 1e300 is still finite.
  EXPECT_THROW(f64.step(action(1e200)), pggpm::Error);
  EXPECT_EQ(f64.state(), before);
  EXPECT_EQ(f64.elapsed_steps(), 1);
  EXPECT_EQ(f64.step(action(-1e150)).reward, -(0.1 * std::pow(1e150, 2.0)));

  MountainCarContinuous f32env(MountainCarActionDtype::kFloat32);
  f32env.reset(3);
  try {
    f32env.step(action(1e39));  // np.array([1e39], dtype=np.float32) is inf
    ADD_FAILURE() << "accepted 1e39 as a float32 action";
  } catch (const pggpm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("float32"), std::string::npos) << e.what();
  }
  EXPECT_EQ(f32env.elapsed_steps(), 0);
  // The float32 action's cost is that of the rounded action.
  EXPECT_EQ(f32env.step(action(0.1)).reward, -(0.1 * std::pow(f32(0.1), 2.0)));
}

TEST(MountainCar, StepBeforeResetIsRejected) {
  MountainCarContinuous env;
  EXPECT_THROW(env.step(action(0.0)), pggpm::Error);
  env.set_state(-0.5, 0.0);
  EXPECT_NO_THROW(env.step(action(0.0)));
}

TEST(MountainCar, StepWithAnActionDtypeEqualsAnEnvironmentOfThatDtype) {
  // step(a, dtype) gives the arithmetic of an action array of that dtype, whatever the
  // constructor's: the same states, rewards and flags as an environment made with it.
  for (const auto dtype : {MountainCarActionDtype::kFloat32, MountainCarActionDtype::kFloat64}) {
    MountainCarContinuous mixed(dtype == MountainCarActionDtype::kFloat32 ? MountainCarActionDtype::kFloat64
                                                                          : MountainCarActionDtype::kFloat32);
    MountainCarContinuous plain(dtype);
    mixed.reset(5);
    plain.reset(5);
    bool differs_from_the_other_dtype = false;
    MountainCarContinuous other(mixed.action_dtype());
    other.reset(5);
    for (int t = 0; t < 300; ++t) {
      const MountainCarContinuous::Action a = MountainCarContinuous::Action::Constant(1.3 * std::sin(0.05 * t) + 0.01);
      const auto m = mixed.step(a, dtype);
      const auto p = plain.step(a);
      const auto o = other.step(a);
      ASSERT_EQ(m.observation(0), p.observation(0)) << t;
      ASSERT_EQ(m.observation(1), p.observation(1)) << t;
      ASSERT_EQ(m.reward, p.reward) << t;
      ASSERT_EQ(m.terminated, p.terminated) << t;
      differs_from_the_other_dtype |= o.reward != p.reward || o.observation != p.observation;
    }
    EXPECT_TRUE(differs_from_the_other_dtype);  // the dtype matters on this path
  }
  MountainCarContinuous env;
  env.reset(0);
  EXPECT_THROW(env.step(MountainCarContinuous::Action::Zero(), static_cast<MountainCarActionDtype>(7)), pggpm::Error);
}

TEST(MountainCar, LoadRejectsAnotherActionDtype) {
  MountainCarContinuous env(MountainCarActionDtype::kFloat32);
  env.reset(1);
  pggpm::io::BinaryWriter w("MCAR", 1);
  env.save(w);
  const std::string record = w.finish();
  MountainCarContinuous other;  // float64 actions
  other.reset(2);
  const Eigen::Vector2d before = other.state();
  pggpm::io::BinaryReader r(record, "MCAR", 1, "mountain car checkpoint");
  try {
    other.load(r);
    ADD_FAILURE() << "accepted a checkpoint with another action dtype";
  } catch (const pggpm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("action dtype 1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(other.state(), before);
}

TEST(MountainCar, SaveLoadKeepsTheStatesNumpyType) {
  // After reset the state is float64, which changes the next step's arithmetic.
  MountainCarContinuous env;
  env.reset(31);
  pggpm::io::BinaryWriter w("MCAR", 1);
  env.save(w);
  const std::string record = w.finish();
  MountainCarContinuous restored;
  restored.set_state(0.0, 0.0);  // a float32 state, overwritten by load
  pggpm::io::BinaryReader r(record, "MCAR", 1, "mountain car checkpoint");
  restored.load(r);
  EXPECT_FALSE(restored.state_is_float32());
  EXPECT_EQ(restored.step(action(0.3)).observation, env.step(action(0.3)).observation);
}

// ----------------------------------------------------------------------------------------
// Hooks for model rollouts.
TEST(MountainCar, TransitionRewardAndTerminalObservation) {
  const Obs valley(-0.5, 0.0), goal(0.46, 0.01), past_but_back(0.5, -0.01);
  EXPECT_EQ(MountainCarContinuous::transition_reward(valley, action(0.5), valley), -(0.1 * 0.25));
  EXPECT_EQ(MountainCarContinuous::transition_reward(valley, action(-3.0), goal), 100.0 - 0.1 * 9.0);
  EXPECT_EQ(MountainCarContinuous::transition_reward(goal, action(0.0), past_but_back), 0.0);
  EXPECT_TRUE(MountainCarContinuous::terminal_observation(goal));
  EXPECT_FALSE(MountainCarContinuous::terminal_observation(past_but_back));
  EXPECT_FALSE(MountainCarContinuous::terminal_observation(valley));
  // The goal as gymnasium compares a float32 position with 0.45: float32(0.45) is in.
  EXPECT_TRUE(MountainCarContinuous::terminal_observation(Obs(f32(0.45), 0.0)));
  EXPECT_LT(f32(0.45), 0.45);
  EXPECT_FALSE(MountainCarContinuous::terminal_observation(Obs(std::nextafter(f32(0.45), 0.0), 0.0)));
}

TEST(MountainCar, ProjectObservation) {
  Obs o(2.0, 0.5);
  MountainCarContinuous::project_observation(o);
  EXPECT_EQ(o, Obs(f32(0.6), f32(0.07)));
  o = Obs(-3.0, -0.2);
  MountainCarContinuous::project_observation(o);
  EXPECT_EQ(o, Obs(f32(-1.2), 0.0));  // at the wall a negative velocity is stopped
  o = Obs(-3.0, 0.01);
  MountainCarContinuous::project_observation(o);
  EXPECT_EQ(o, Obs(f32(-1.2), 0.01));
  o = Obs(0.1, -0.2);
  MountainCarContinuous::project_observation(o);
  EXPECT_EQ(o, Obs(0.1, -f32(0.07)));
  o = Obs(std::nan(""), 0.0);
  MountainCarContinuous::project_observation(o);
  EXPECT_TRUE(std::isnan(o(0)));
  // Every observation a step gives is a fixed point.
  MountainCarContinuous env;
  env.reset(8);
  for (int t = 0; t < 500; ++t) {
    const auto r = env.step(action(t % 40 < 20 ? 1.0 : -1.0));
    Obs p = r.observation;
    MountainCarContinuous::project_observation(p);
    ASSERT_EQ(p, r.observation) << t;
  }
}

}  // namespace
