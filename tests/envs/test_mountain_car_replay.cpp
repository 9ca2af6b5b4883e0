// SPDX-License-Identifier: MIT
// Replays gymnasium 1.4.0 MountainCarContinuous-v0, recorded by
// tools/record_gymnasium_fixtures.py into data/reference/ (see its README), through the
// shared harness (gymnasium_fixture.hpp): the resets of seeds 0..199 (each followed by two
// unseeded resets), resets with low/high options, and 27 episodes with float64 and float32
// actions (random inside and outside [−1, 1], energy pumping to the goal, the left wall and
// the velocity clip from set states, stepping past the goal and past the time limit); and
// the shared seeding, checkpoint, bad-action and time-limit tests. Everything bit for bit: state, observation,
// reward, flags.
#include "pggpm/envs/mountain_car.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "gymnasium_fixture.hpp"

namespace {

using pggpm::envs::MountainCarActionDtype;
using pggpm::envs::MountainCarContinuous;
using pggpm::test::CsvTable;
namespace gym = pggpm::test::gymnasium;

struct MountainCarSpec {
  using Env = MountainCarContinuous;
  using Options = pggpm::envs::MountainCarResetOptions;
  static constexpr std::array<const char*, 2> kStateColumns = {"position", "velocity"};
  static constexpr std::array<const char*, 2> kObservationColumns = {"obs_position", "obs_velocity"};
  static constexpr std::array<const char*, 1> kActionColumns = {"action"};

  static Options options(const CsvTable& t, std::size_t row) {
    Options o;
    if (t.has("low") && !t.empty(row, "low")) o.low = t.f64(row, "low");
    if (t.has("high") && !t.empty(row, "high")) o.high = t.f64(row, "high");
    return o;
  }
  // The recorder used one environment per action dtype (a constructor argument here).
  static std::string environment_key(const CsvTable& episodes, std::size_t row) {
    return episodes.text(row, "action_dtype");
  }
  static Env make(const CsvTable& episodes, std::size_t row) {
    return Env(episodes.text(row, "action_dtype") == "float32" ? MountainCarActionDtype::kFloat32
                                                               : MountainCarActionDtype::kFloat64);
  }
  static bool start(Env& env, const CsvTable& episodes, std::size_t row) {
    if (episodes.empty(row, "set_position")) return false;
    env.set_state(episodes.f64(row, "set_position"), episodes.f64(row, "set_velocity"));
    return true;
  }
  static gym::Tolerance tolerance(const CsvTable&, std::size_t) { return {}; }  // bit for bit
  static void count(const CsvTable& steps, std::size_t row, gym::ReplayStats& stats) {
    const float position = steps.f32(row, "obs_position"), velocity = steps.f32(row, "obs_velocity");
    if (std::fabs(steps.f64(row, "action")) > 1.0) ++stats.counts["out-of-bound actions"];
    if (std::fabs(steps.f64(row, "action")) == 1.0) ++stats.counts["actions of exactly +-1"];
    if (position == static_cast<float>(MountainCarContinuous::kMinPosition) && velocity == 0.0f)
      ++stats.counts["left-wall stops"];
    if (std::fabs(velocity) == static_cast<float>(MountainCarContinuous::kMaxSpeed)) ++stats.counts["velocity clipped"];
  }
  static MountainCarContinuous::Action action_at(int t) {
    return MountainCarContinuous::Action::Constant(1.3 * std::sin(0.11 * t));
  }
  // No force: the car swings in the valley and never reaches the goal.
  static MountainCarContinuous::Action idle_action() { return MountainCarContinuous::Action::Constant(0.0); }
};

TEST(MountainCarReplay, ResetsOfSeeds0To199AndTheirContinuationsAreExact) {
  gym::expect_resets_of_seeds<MountainCarSpec>("mountain_car_resets.csv", 200);
}

TEST(MountainCarReplay, ResetsWithOptionsAreExact) {
  EXPECT_GE(gym::replay_resets<MountainCarSpec>("mountain_car_reset_options.csv").size(), 6u);
}

TEST(MountainCarReplay, EpisodesMatchGymnasiumBitForBit) {
  const gym::ReplayStats stats =
      gym::replay_episodes<MountainCarSpec>("mountain_car_episodes.csv", "mountain_car_steps.csv");
  stats.print("MountainCarContinuous-v0");
  // The fixture exercises what the port must get right.
  EXPECT_GE(stats.transitions, 10000);
  EXPECT_GE(stats.terminations, 10);
  EXPECT_GE(stats.truncations, 10);
  EXPECT_GE(stats.counts.at("out-of-bound actions"), 1000);
  EXPECT_GE(stats.counts.at("actions of exactly +-1"), 100);
  EXPECT_GE(stats.counts.at("left-wall stops"), 10);
  EXPECT_GE(stats.counts.at("velocity clipped"), 10);
  EXPECT_GE(stats.errors.size(), 2u);  // float64 and float32 actions
  EXPECT_GE(stats.kinds.size(), 12u);
}

// The hooks on every recorded transition: the transition reward is step()'s, and the
// terminal observation is the termination (the fixture has no step ending on the one
// ambiguous position value, mountain_car.hpp).
TEST(MountainCarReplay, HooksAgreeWithEveryRecordedTransition) {
  const CsvTable steps("mountain_car_steps.csv");
  int checked = 0, terminal = 0;
  for (std::size_t r = 1; r < steps.size(); ++r) {
    if (steps.u64(r, "t") == 0) continue;
    const MountainCarContinuous::Observation before(steps.f32(r - 1, "obs_position"), steps.f32(r - 1, "obs_velocity"));
    const MountainCarContinuous::Observation after(steps.f32(r, "obs_position"), steps.f32(r, "obs_velocity"));
    const MountainCarContinuous::Action a = MountainCarContinuous::Action::Constant(steps.f64(r, "action"));
    const bool terminated = steps.u64(r, "terminated") == 1;
    EXPECT_EQ(MountainCarContinuous::terminal_observation(after), terminated) << "row " << r;
    EXPECT_EQ(MountainCarContinuous::transition_reward(before, a, after), steps.f64(r, "reward")) << "row " << r;
    ++checked;
    terminal += terminated ? 1 : 0;
  }
  EXPECT_GE(checked, 10000);
  EXPECT_GE(terminal, 10);
}

}  // namespace

PGGPM_GYMNASIUM_ENVIRONMENT_TESTS(MountainCar, MountainCarSpec);
