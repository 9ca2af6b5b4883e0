// SPDX-License-Identifier: MIT
// LunarLander unit tests: the contract, each reward piece, the termination rules and
// their order, the observation scaling, seeding, bad actions, clipping, checkpoints and
// rebuilding the world. Expected values follow gymnasium's lunar_lander.py formulas
// (written out here independently of the port) or a second run of the environment
// (determinism, save/load); the comparisons with recorded gymnasium runs are in
// test_lunar_lander_reference.cpp.
#include "pggpm/envs/lunar_lander.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/fp.hpp"
#include "pggpm/envs/environment.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/io/rng_record.hpp"

namespace {

using pggpm::envs::LunarLander;
using Action = LunarLander::Action;
using Observation = LunarLander::Observation;

Action act(double a0, double a1) { return Action(a0, a1); }

static_assert(pggpm::envs::is_environment_v<LunarLander>);
static_assert(!pggpm::envs::is_model_rollout_environment_v<LunarLander>);
static_assert(LunarLander::kObservationDim == 8 && LunarLander::kActionDim == 2 &&
              LunarLander::kMaxEpisodeSteps == 1000);

/// gymnasium's shaping, written out: −100‖(s0,s1)‖ − 100‖(s2,s3)‖ − 100|s4| + 10 s6 + 10 s7.
double gym_shaping(const Observation& s) {
  return -100 * std::sqrt(s(0) * s(0) + s(1) * s(1)) - 100 * std::sqrt(s(2) * s(2) + s(3) * s(3)) -
         100 * std::abs(s(4)) + 10 * s(6) + 10 * s(7);
}

/// gymnasium's main and side engine powers of an action.
double gym_main_power(double a0) {
  a0 = std::min(1.0, std::max(-1.0, a0));
  return a0 > 0.0 ? (std::min(a0, 1.0) + 1.0) * 0.5 : 0.0;
}
double gym_side_power(double a1) {
  a1 = std::min(1.0, std::max(-1.0, a1));
  return std::abs(a1) > 0.5 ? std::min(std::max(std::abs(a1), 0.5), 1.0) : 0.0;
}

void expect_same(const LunarLander::Result& a, const LunarLander::Result& b, const std::string& where) {
  for (int i = 0; i < 8; ++i) EXPECT_EQ(a.observation(i), b.observation(i)) << where << " obs" << i;
  EXPECT_EQ(a.reward, b.reward) << where;
  EXPECT_EQ(a.terminated, b.terminated) << where;
  EXPECT_EQ(a.truncated, b.truncated) << where;
}

/// Steps both environments with the heuristic's actions (computed from `a`) until the
/// episode ends or `steps` pass, expecting identical results.
void expect_lockstep(LunarLander& a, LunarLander& b, int steps) {
  for (int k = 0; k < steps; ++k) {
    const Action u = LunarLander::heuristic(a.observation());
    const auto ra = a.step(u), rb = b.step(u);
    expect_same(ra, rb, "step " + std::to_string(k));
    if (ra.done()) break;
  }
}

/// Runs gymnasium's heuristic on a copy of the observation shifted by `offset` (a
/// controller that aims elsewhere) until the episode ends or `max_steps` pass.
LunarLander::Result fly(LunarLander& env, Observation obs, const Observation& offset, int max_steps) {
  LunarLander::Result r{obs, 0.0, false, false};
  for (int k = 0; k < max_steps && !r.done(); ++k) {
    r = env.step(LunarLander::heuristic(r.observation + offset));
  }
  return r;
}

// ------------------------------------------------------------------------------------------
TEST(LunarLander, ActionBoundsAreGymnasiumsBox) {
  const LunarLander env;
  EXPECT_EQ(env.action_low(), act(-1, -1));
  EXPECT_EQ(env.action_high(), act(1, 1));
}

TEST(LunarLander, GravityOutsideGymnasiumsRangeIsRejected) {
  EXPECT_THROW(LunarLander{0.0}, pggpm::Error);
  EXPECT_THROW(LunarLander{-12.0}, pggpm::Error);
  EXPECT_THROW(LunarLander{std::numeric_limits<double>::quiet_NaN()}, pggpm::Error);
  EXPECT_NO_THROW(LunarLander{-1.62});
}

TEST(LunarLander, ObservationIsGymnasiumsScalingOfTheBodiesRoundedToFloat32) {
  LunarLander env;
  env.reset(3);
  for (int k = 0; k < 40; ++k) {
    const auto r = env.step(act(k % 3 == 0 ? 0.8 : -1.0, k % 5 == 0 ? 0.9 : (k % 7 == 0 ? -0.7 : 0.0)));
    const auto b = env.bodies();
    const Observation& s = env.state();
    const double H = 400.0 / 30.0;
    EXPECT_DOUBLE_EQ(s(0), (b.x - 10.0) / 10.0);
    EXPECT_DOUBLE_EQ(s(1), (b.y - (H / 4 + 18.0 / 30.0)) / (H / 2));
    EXPECT_DOUBLE_EQ(s(2), b.vx * 10.0 / 50.0);
    EXPECT_DOUBLE_EQ(s(3), b.vy * (H / 2) / 50.0);
    EXPECT_EQ(s(4), b.angle);
    EXPECT_DOUBLE_EQ(s(5), 20.0 * b.angular_velocity / 50.0);
    EXPECT_EQ(s(6), b.leg_contact[0] ? 1.0 : 0.0);
    EXPECT_EQ(s(7), b.leg_contact[1] ? 1.0 : 0.0);
    for (int i = 0; i < 8; ++i) {
      EXPECT_EQ(r.observation(i), static_cast<double>(static_cast<float>(s(i)))) << "obs" << i;
      EXPECT_EQ(env.observation()(i), r.observation(i));
    }
  }
}

TEST(LunarLander, ShapingIsGymnasiumsFormula) {
  Observation s;
  s << 0.3, 0.4, 0.6, 0.8, -0.5, 2.0, 1.0, 0.0;
  EXPECT_NEAR(LunarLander::shaping(s), -100 * 0.5 - 100 * 1.0 - 100 * 0.5 + 10, 1e-12);
  s << -0.1, 0.2, -0.3, 0.05, 0.25, -1.0, 1.0, 1.0;
  EXPECT_NEAR(LunarLander::shaping(s), gym_shaping(s), 1e-12);
  EXPECT_GT(LunarLander::shaping(s), LunarLander::shaping((Observation() << s.head<6>(), 0.0, 0.0).finished()));
}

TEST(LunarLander, ResetTakesTheFirstStepSoTheFirstRewardIsAShapingDifference) {
  LunarLander env;
  env.reset(0);
  EXPECT_EQ(env.elapsed_steps(), 0);
  // prev_shaping was set by reset's own step (gymnasium's step([0, 0]) with prev_shaping None).
  EXPECT_EQ(env.current_shaping(), LunarLander::shaping(env.state()));
  const double before = env.current_shaping();
  const auto r = env.step(act(0, 0));
  EXPECT_EQ(r.reward, LunarLander::shaping(env.state()) - before);
  EXPECT_NE(r.reward, 0.0);
  EXPECT_NEAR(LunarLander::shaping(env.state()), gym_shaping(env.state()), 1e-9);
}

TEST(LunarLander, EngineCostsAreChargedAsGymnasiumDoes) {
  const Action actions[] = {act(0, 0),    act(-1, 0.5),  act(1e-4, 0),  act(0.5, -0.75), act(1, 1),
                            act(2.0, -3), act(0.3, 0.6), act(-0.2, -1), act(0.9, 0.51),  act(0, -0.5)};
  for (const Action& a : actions) {
    LunarLander env;
    env.reset(11);
    env.step(act(0.2, 0.0));
    const double before = env.current_shaping();
    const auto r = env.step(a);
    const double m = gym_main_power(a(0)), s = gym_side_power(a(1));
    double expected = LunarLander::shaping(env.state()) - before;
    expected -= pggpm::fp::round_product(m * 0.30);  // as Python: rounded, not fused
    expected -= pggpm::fp::round_product(s * 0.03);
    EXPECT_EQ(r.reward, expected) << "action " << a.transpose();
    EXPECT_NEAR(LunarLander::engine_cost(a), 0.3 * m + 0.03 * s, 1e-15) << "action " << a.transpose();
  }
  EXPECT_NEAR(LunarLander::engine_cost(act(1, -1)), 0.33, 1e-15);
  EXPECT_NEAR(LunarLander::engine_cost(act(1e-9, 0.5)), 0.15, 1e-9);  // main at 50%, side off at 0.5
  EXPECT_EQ(LunarLander::engine_cost(act(0, 0.5)), 0.0);
  EXPECT_EQ(LunarLander::engine_cost(act(-1, 0)), 0.0);
}

TEST(LunarLander, LegContactAddsTenPerLegToTheShaping) {
  LunarLander env;
  auto r = LunarLander::Result{env.reset(0), 0.0, false, false};
  int steps = 0;
  while (r.observation(6) == 0.0 && r.observation(7) == 0.0 && !r.done() && steps < 1000) {
    r = env.step(LunarLander::heuristic(r.observation));
    ++steps;
  }
  ASSERT_TRUE(r.observation(6) == 1.0 || r.observation(7) == 1.0) << "no leg touched in " << steps << " steps";
  const Observation& s = env.state();
  Observation no_legs = s;
  no_legs(6) = no_legs(7) = 0.0;
  EXPECT_NEAR(env.current_shaping() - LunarLander::shaping(no_legs), 10.0 * (s(6) + s(7)), 1e-12);
  const auto b = env.bodies();
  EXPECT_EQ(s(6), b.leg_contact[0] ? 1.0 : 0.0);
  EXPECT_EQ(s(7), b.leg_contact[1] ? 1.0 : 0.0);
  EXPECT_FALSE(b.game_over);
}

TEST(LunarLander, ACrashTerminatesWithMinus100AndRestStillWinsAfterIt) {
  LunarLander env;
  env.reset(0);
  LunarLander::Result r{};
  int k = 0;
  for (; k < 1000; ++k) {
    r = env.step(act(-1, 0));  // engines off: the lander falls onto its body
    if (r.terminated) break;
  }
  ASSERT_TRUE(r.terminated);
  const auto b = env.bodies();
  ASSERT_TRUE(b.game_over) << "the free fall ended without a crash at step " << k;
  ASSERT_TRUE(b.awake);
  EXPECT_EQ(r.reward, -100.0);
  // gymnasium keeps the game-over flag; stepping on, every step is −100 until the lander
  // sleeps, and then +100 (the rest check comes second).
  int more = 0;
  for (; more < 2000 && env.bodies().awake; ++more) {
    r = env.step(act(0, 0));
    ASSERT_TRUE(r.terminated);
    EXPECT_EQ(r.reward, env.bodies().awake ? -100.0 : 100.0);
  }
  ASSERT_FALSE(env.bodies().awake) << "the crashed lander never came to rest";
  EXPECT_TRUE(env.bodies().game_over);
  EXPECT_EQ(r.reward, 100.0);
}

TEST(LunarLander, LeavingTheScreenTerminatesWithMinus100) {
  LunarLander env;
  const Observation obs = env.reset(5);
  Observation offset = Observation::Zero();
  offset(0) = -1.6;  // the controller believes it is 1.6 to the left: it flies off to the right
  const auto r = fly(env, obs, offset, 1000);
  ASSERT_TRUE(r.terminated);
  EXPECT_GE(std::abs(env.state()(0)), 1.0);
  EXPECT_FALSE(env.bodies().game_over);
  EXPECT_EQ(r.reward, -100.0);
}

TEST(LunarLander, LandingAtRestTerminatesWithPlus100) {
  LunarLander env;
  const auto r = fly(env, env.reset(0), Observation::Zero(), 1000);
  ASSERT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_FALSE(env.bodies().awake);
  EXPECT_FALSE(env.bodies().game_over);
  EXPECT_EQ(r.reward, 100.0);
}

TEST(LunarLander, TheTimeLimitTruncatesWithoutTerminating) {
  LunarLander env;
  const Observation obs = env.reset(1);
  Observation offset = Observation::Zero();
  offset(1) = -0.6;  // the controller believes it is lower than it is: it hovers
  LunarLander::Result r{obs, 0.0, false, false};
  for (int k = 1; k <= 1000; ++k) {
    r = env.step(LunarLander::heuristic(r.observation + offset));
    ASSERT_FALSE(r.terminated) << "step " << k;
    ASSERT_EQ(r.truncated, k == 1000) << "step " << k;
  }
  EXPECT_EQ(env.elapsed_steps(), 1000);
  r = env.step(act(0, 0));  // stepping past the limit is allowed; it stays truncated
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(env.elapsed_steps(), 1001);
}

// ------------------------------------------------------------------------------------------
TEST(LunarLander, NonFiniteActionsAreRejectedAndLeaveTheEnvironmentUntouched) {
  LunarLander env;
  env.reset(2);
  env.step(act(0.5, 0.7));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto rng = env.rng();
  const Observation obs = env.observation();
  for (const Action& a : {act(nan, 0), act(0, nan), act(inf, 0), act(0, -inf)}) {
    try {
      env.step(a);
      ADD_FAILURE() << "accepted " << a.transpose();
    } catch (const pggpm::Error& e) {
      EXPECT_NE(std::string(e.what()).find("action must be finite"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(env.rng(), rng);
  EXPECT_EQ(env.observation(), obs);
  EXPECT_EQ(env.elapsed_steps(), 1);
}

TEST(LunarLander, StepBeforeResetIsRejected) {
  LunarLander env;
  EXPECT_THROW(env.step(act(0, 0)), pggpm::Error);
  EXPECT_THROW(env.bodies(), pggpm::Error);
}

TEST(LunarLander, OutOfRangeActionsAreClippedAsGymnasiumDoes) {
  // Pairs that gymnasium treats identically: clip to [−1, 1]; main off for a0 ≤ 0; side
  // off for |a1| ≤ 0.5.
  const std::pair<Action, Action> same[] = {{act(5, -7), act(1, -1)},
                                            {act(-3, 0), act(0, 0)},
                                            {act(0, 0.5), act(0, 0)},
                                            {act(0, -0.5), act(-1, 0.2)},
                                            {act(1e9, 1e9), act(1, 1)}};
  for (const auto& [a, b] : same) {
    LunarLander x, y;
    x.reset(7);
    y.reset(7);
    for (int k = 0; k < 30; ++k) expect_same(x.step(a), y.step(b), "step " + std::to_string(k));
  }
  LunarLander x, y;  // and a difference inside the range matters
  x.reset(7);
  y.reset(7);
  EXPECT_NE(x.step(act(0.9, 0)).observation, y.step(act(1, 0)).observation);
}

// ------------------------------------------------------------------------------------------
TEST(LunarLander, SameSeedSameEpisodeAndAResetRebuildsTheWorld) {
  LunarLander a, b;
  // b first plays another episode: its world must be rebuilt with nothing left over.
  b.reset(99);
  for (int k = 0; k < 300; ++k) b.step(act(k % 2 ? 1.0 : -1.0, 0.8));
  const Observation oa = a.reset(4), ob = b.reset(4);
  EXPECT_EQ(oa, ob);
  expect_lockstep(a, b, 400);
}

TEST(LunarLander, UnseededResetsContinueTheStreamAndTheFirstOneIsSeedZero) {
  LunarLander fresh, seeded;
  EXPECT_EQ(fresh.reset(), seeded.reset(0));
  EXPECT_EQ(fresh.terrain_draws(), seeded.terrain_draws());
  // A later unseeded reset draws from where the previous episode left the generator.
  fresh.step(act(0, 0));
  seeded.step(act(0, 0));
  const auto before = fresh.rng();
  fresh.reset();
  pggpm::Pcg64 expected = before;
  EXPECT_EQ(fresh.terrain_draws()[0], expected.uniform(0.0, 400.0 / 30.0 / 2));
  EXPECT_NE(fresh.terrain_draws(), seeded.terrain_draws());
}

TEST(LunarLander, ManyWorldsAreBuiltAndDestroyedCleanly) {
  // Under the asan preset LeakSanitizer checks that every world, body, fixture, joint and
  // contact is freed; here the episodes must also repeat exactly.
  LunarLander env;
  const Observation first = env.reset(21);
  for (int episode = 0; episode < 60; ++episode) {
    EXPECT_EQ(env.reset(21), first) << "episode " << episode;
    for (int k = 0; k < 60; ++k) env.step(act(k % 3 ? -1.0 : 0.6, (k % 4) - 1.5));
  }
  LunarLander moved(std::move(env));
  EXPECT_EQ(moved.reset(21), first);
  LunarLander assigned;
  assigned = std::move(moved);
  EXPECT_EQ(assigned.reset(21), first);
}

TEST(LunarLander, SaveLoadContinuesBitForBit) {
  LunarLander a;
  a.reset(8);
  for (int k = 0; k < 70; ++k) a.step(LunarLander::heuristic(a.observation()));
  pggpm::io::BinaryWriter w("LLTS", 1);
  a.save(w);
  const std::string record = w.finish();

  LunarLander b;
  b.reset(123);  // whatever it held is replaced
  pggpm::io::BinaryReader r(record, "LLTS", 1, "lander checkpoint");
  b.load(r);
  EXPECT_EQ(b.elapsed_steps(), a.elapsed_steps());
  EXPECT_EQ(b.rng(), a.rng());
  EXPECT_EQ(b.observation(), a.observation());
  expect_lockstep(a, b, 300);
}

TEST(LunarLander, LoadRejectsAMismatchedOrCorruptRecordAndKeepsItsState) {
  LunarLander a;
  a.reset(8);
  for (int k = 0; k < 10; ++k) a.step(act(0.7, 0));
  pggpm::io::BinaryWriter w("LLTS", 1);
  a.save(w);
  const std::string record = w.finish();

  LunarLander moon(-1.62);
  moon.reset(3);
  const Observation kept = moon.observation();
  pggpm::io::BinaryReader r1(record, "LLTS", 1, "lander checkpoint");
  EXPECT_THROW(moon.load(r1), pggpm::Error);  // other gravity
  EXPECT_EQ(moon.observation(), kept);

  // A record whose generator does not match its actions (an action flipped).
  pggpm::io::BinaryWriter bad("LLTS", 1);
  bad.pod(-10.0);
  bad.boolean(true);
  pggpm::io::write_pcg64(bad, pggpm::Pcg64(8));
  pggpm::io::write_pcg64(bad, pggpm::Pcg64(9));
  bad.pod(std::int64_t{1});
  bad.pod(std::uint64_t{1});
  bad.pod(0.0);
  bad.pod(0.0);
  const std::string bad_record = bad.finish();
  LunarLander c;
  c.reset(3);
  const Observation c_kept = c.observation();
  pggpm::io::BinaryReader r2(bad_record, "LLTS", 1, "lander checkpoint");
  try {
    c.load(r2);
    ADD_FAILURE() << "loaded an inconsistent record";
  } catch (const pggpm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("lander checkpoint"), std::string::npos) << e.what();
  }
  EXPECT_EQ(c.observation(), c_kept);
}

}  // namespace

namespace {

// The model-rollout hooks: the projection rounds the contact flags, and every real
// observation is a fixed point of it (including angles beyond gymnasium's ±2π box, which
// these spinning episodes reach); a terminal observation ends the real episode.
TEST(LunarLanderHooks, ProjectionRoundsTheContactsOnly) {
  static_assert(!pggpm::envs::has_known_reward_v<LunarLander>);
  Observation o;
  o << 3.0, -2.6, 10.5, -11.0, 7.0, -0.5, 0.49, 0.51;
  Observation expected = o;
  expected(6) = 0.0;
  expected(7) = 1.0;
  LunarLander::project_observation(o);
  EXPECT_EQ(o, expected);
  o(0) = std::numeric_limits<double>::quiet_NaN();
  o(6) = std::numeric_limits<double>::quiet_NaN();
  LunarLander::project_observation(o);
  EXPECT_TRUE(std::isnan(o(0)));
  EXPECT_TRUE(std::isnan(o(6)));
}

// transition_reward is step()'s reward on every real transition that did not terminate
// (up to the observations' float32 rounding), and −100 off the screen.
TEST(LunarLanderHooks, RealObservationsAreFixedPointsAndTerminalObservationsEndEpisodes) {
  LunarLander env;
  pggpm::Pcg64 rng(7);
  int terminal_seen = 0, transitions_checked = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    Observation before = env.reset(seed);
    for (int t = 0; t < 1000; ++t) {
      // Strong random side thrust, so some episodes leave the screen.
      const Action a(rng.uniform(-1.0, 1.0), seed % 2 ? 1.0 : -1.0);
      const auto r = env.step(a);
      Observation p = r.observation;
      LunarLander::project_observation(p);
      ASSERT_EQ(p, r.observation) << "seed " << seed << " step " << t;
      if (!r.terminated) {
        EXPECT_NEAR(LunarLander::transition_reward(before, a, r.observation), r.reward, 1e-4)
            << "seed " << seed << " step " << t;
        ++transitions_checked;
      }
      if (LunarLander::terminal_observation(r.observation)) {
        EXPECT_EQ(LunarLander::transition_reward(before, a, r.observation), -100.0);
        ++terminal_seen;
        EXPECT_TRUE(r.terminated) << "seed " << seed << " step " << t;
        EXPECT_EQ(r.reward, -100.0);
      }
      if (r.terminated || r.truncated) break;
      before = r.observation;
    }
  }
  EXPECT_GT(transitions_checked, 1000);
  EXPECT_GT(terminal_seen, 0) << "no episode left the screen: the test did not exercise the hook";
}

}  // namespace
