// SPDX-License-Identifier: MIT
// Replays gymnasium 1.4.0 Pendulum-v1, recorded by tools/record_gymnasium_fixtures.py into
// data/reference/ (see its README), through the shared harness (gymnasium_fixture.hpp): the
// reset states of seeds 0..99 (each followed by two unseeded resets), resets with
// x_init/y_init options, and 30 episodes (random, saturated and velocity-clipping actions,
// set states, other g, float32 actions); and the shared seeding, checkpoint, bad-action
// and time-limit tests.
//
// Tolerances: resets exact; with double actions states and rewards within 1e-9 and
// observations equal up to float32 rounding (one float32 ulp, which a 1e-9 state difference
// could flip); terminated/truncated exact. float32-action episodes, whose torque term NumPy
// computes in float32, within 1e-6 (data/reference/README.md). The largest differences
// seen are printed.
#include "pggpm/envs/pendulum.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "gymnasium_fixture.hpp"

namespace {

using pggpm::envs::Pendulum;
using pggpm::test::CsvTable;
namespace gym = pggpm::test::gymnasium;

struct PendulumSpec {
  using Env = Pendulum;
  using Options = pggpm::envs::PendulumResetOptions;
  static constexpr std::array<const char*, 2> kStateColumns = {"theta", "theta_dot"};
  static constexpr std::array<const char*, 3> kObservationColumns = {"obs_cos", "obs_sin", "obs_theta_dot"};
  static constexpr std::array<const char*, 1> kActionColumns = {"action"};

  static Options options(const CsvTable& t, std::size_t row) {
    Options o;
    if (t.has("x_init") && !t.empty(row, "x_init")) o.x_init = t.f64(row, "x_init");
    if (t.has("y_init") && !t.empty(row, "y_init")) o.y_init = t.f64(row, "y_init");
    return o;
  }
  static std::string environment_key(const CsvTable& episodes, std::size_t row) { return episodes.text(row, "g"); }
  static Env make(const CsvTable& episodes, std::size_t row) { return Env(episodes.f64(row, "g")); }
  static bool start(Env& env, const CsvTable& episodes, std::size_t row) {
    if (episodes.empty(row, "set_theta")) return false;
    env.set_state(episodes.f64(row, "set_theta"), episodes.f64(row, "set_theta_dot"));
    return true;
  }
  static gym::Tolerance tolerance(const CsvTable& episodes, std::size_t row) {
    if (episodes.text(row, "action_dtype") == "float32") return {1e-6, 1e-6, 1e-6, 0};
    return {1e-9, 1e-9, 0, 1};
  }
  static void count(const CsvTable& steps, std::size_t row, gym::ReplayStats& stats) {
    if (std::fabs(steps.f64(row, "action")) > Pendulum::kMaxTorque) ++stats.counts["saturated actions"];
    if (std::fabs(steps.f64(row, "theta_dot")) == Pendulum::kMaxSpeed) ++stats.counts["velocity clipped"];
  }
  static Pendulum::Action action_at(int t) { return Pendulum::Action::Constant(2.5 * std::sin(0.37 * t)); }
  static Pendulum::Action idle_action() { return Pendulum::Action::Constant(2.0); }  // Pendulum never terminates
};

TEST(PendulumReplay, ResetsOfSeeds0To99AndTheirContinuationsAreExact) {
  gym::expect_resets_of_seeds<PendulumSpec>("pendulum_resets.csv", 100);
}

TEST(PendulumReplay, ResetsWithOptionsAreExact) {
  EXPECT_GE(gym::replay_resets<PendulumSpec>("pendulum_reset_options.csv").size(), 6u);
}

TEST(PendulumReplay, EpisodesMatchGymnasium) {
  const gym::ReplayStats stats = gym::replay_episodes<PendulumSpec>("pendulum_episodes.csv", "pendulum_steps.csv");
  stats.print("Pendulum-v1");
  // The fixture exercises what the port must get right.
  EXPECT_GE(stats.transitions, 4000);
  EXPECT_GE(stats.counts.at("velocity clipped"), 100);
  EXPECT_GE(stats.counts.at("saturated actions"), 500);
  EXPECT_GE(stats.truncations, 15);
  EXPECT_EQ(stats.terminations, 0);
  EXPECT_GE(stats.kinds.size(), 10u);
  ::testing::Test::RecordProperty("max_state_error_f64_actions", std::to_string(stats.errors.at("float64").state));
  ::testing::Test::RecordProperty("max_reward_error_f64_actions", std::to_string(stats.errors.at("float64").reward));
}

}  // namespace

PGGPM_GYMNASIUM_ENVIRONMENT_TESTS(Pendulum, PendulumSpec);
