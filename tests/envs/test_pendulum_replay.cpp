// SPDX-License-Identifier: MIT
// Replays gymnasium 1.4.0 Pendulum-v1, recorded by tools/record_pendulum_fixtures.py into
// data/reference/ (see its README): the reset states of seeds 0..99 (each followed by two
// unseeded resets), resets with x_init/y_init options, and 30 episodes (random, saturated
// and velocity-clipping actions, set states, other g, float32 actions).
//
// Tolerances (the issue's): resets exact; with double actions states and rewards within
// 1e-9 and observations equal up to float32 rounding (one float32 ulp, which a 1e-9
// state difference could flip); terminated/truncated exact. float32-action episodes, whose
// torque term NumPy computes in float32, within 1e-6 (data/reference/README.md).
// The largest differences seen are printed.
#include "pggpm/envs/pendulum.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "csv_fixture.hpp"

namespace {

using pggpm::envs::Pendulum;
using pggpm::envs::PendulumResetOptions;
using pggpm::test::CsvTable;

/// One float32 unit in the last place at x.
double f32_ulp(float x) {
  const float a = std::fabs(x);
  return static_cast<double>(std::nextafter(a, INFINITY) - a);
}

void expect_observation_exact(const Pendulum::Observation& obs, const CsvTable& t, std::size_t row,
                              const std::string& where) {
  EXPECT_EQ(obs(0), static_cast<double>(t.f32(row, "obs_cos"))) << where;
  EXPECT_EQ(obs(1), static_cast<double>(t.f32(row, "obs_sin"))) << where;
  EXPECT_EQ(obs(2), static_cast<double>(t.f32(row, "obs_theta_dot"))) << where;
}

TEST(PendulumReplay, ResetsOfSeeds0To99AndTheirContinuationsAreExact) {
  const CsvTable t("pendulum_resets.csv");
  ASSERT_EQ(t.size(), 300u);
  Pendulum env;
  std::set<std::uint64_t> seeds;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::uint64_t seed = t.u64(i, "seed");
    const std::uint64_t k = t.u64(i, "reset_index");
    seeds.insert(seed);
    const Pendulum::Observation obs = k == 0 ? env.reset(seed) : env.reset();
    const std::string where = "seed " + std::to_string(seed) + " reset " + std::to_string(k);
    EXPECT_EQ(env.state()(0), t.f64(i, "theta")) << where;
    EXPECT_EQ(env.state()(1), t.f64(i, "theta_dot")) << where;
    expect_observation_exact(obs, t, i, where);
    EXPECT_EQ(env.elapsed_steps(), 0);
  }
  EXPECT_EQ(seeds.size(), 100u);
  EXPECT_EQ(*seeds.rbegin(), 99u);
}

TEST(PendulumReplay, ResetsWithOptionsAreExact) {
  const CsvTable t("pendulum_reset_options.csv");
  ASSERT_GE(t.size(), 6u);
  Pendulum env;
  for (std::size_t i = 0; i < t.size(); ++i) {
    PendulumResetOptions options;
    if (!t.empty(i, "x_init")) options.x_init = t.f64(i, "x_init");
    if (!t.empty(i, "y_init")) options.y_init = t.f64(i, "y_init");
    const Pendulum::Observation obs = env.reset(t.u64(i, "seed"), options);
    const std::string where = "row " + std::to_string(i);
    EXPECT_EQ(env.state()(0), t.f64(i, "theta")) << where;
    EXPECT_EQ(env.state()(1), t.f64(i, "theta_dot")) << where;
    expect_observation_exact(obs, t, i, where);
  }
}

struct MaxErrors {
  double state = 0, reward = 0, obs = 0, obs_ulps = 0;
};

TEST(PendulumReplay, EpisodesMatchGymnasium) {
  const CsvTable episodes("pendulum_episodes.csv");
  const CsvTable steps("pendulum_steps.csv");
  ASSERT_GE(episodes.size(), 20u);

  // Rows of each episode, in file order.
  std::map<std::uint64_t, std::vector<std::size_t>> rows;
  for (std::size_t i = 0; i < steps.size(); ++i) rows[steps.u64(i, "episode")].push_back(i);

  std::map<double, std::unique_ptr<Pendulum>> envs;  // one per g, reused in order as the recorder did
  MaxErrors f64_errors, f32_errors;
  int transitions = 0, clipped = 0, saturated = 0, truncations = 0;
  std::set<std::string> kinds;
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    const std::uint64_t id = episodes.u64(e, "episode");
    const double g = episodes.f64(e, "g");
    auto& slot = envs[g];
    if (!slot) slot = std::make_unique<Pendulum>(g);
    Pendulum& env = *slot;
    kinds.insert(episodes.text(e, "kind"));
    const bool float32_actions = episodes.text(e, "action_dtype") == "float32";
    const double state_tol = float32_actions ? 1e-6 : 1e-9;
    const double reward_tol = float32_actions ? 1e-6 : 1e-9;
    MaxErrors& err = float32_actions ? f32_errors : f64_errors;

    std::optional<std::uint64_t> seed;
    if (!episodes.empty(e, "seed")) seed = episodes.u64(e, "seed");
    PendulumResetOptions options;
    if (!episodes.empty(e, "x_init")) options.x_init = episodes.f64(e, "x_init");
    if (!episodes.empty(e, "y_init")) options.y_init = episodes.f64(e, "y_init");
    Pendulum::Observation obs = env.reset(seed, options);
    if (!episodes.empty(e, "set_theta")) {
      env.set_state(episodes.f64(e, "set_theta"), episodes.f64(e, "set_theta_dot"));
      obs = env.observation();
    }

    const auto& ep_rows = rows.at(id);
    ASSERT_EQ(ep_rows.size(), episodes.u64(e, "steps") + 1) << "episode " << id;
    const std::size_t r0 = ep_rows[0];
    ASSERT_EQ(steps.u64(r0, "t"), 0u);
    const std::string where0 = "episode " + std::to_string(id) + " reset";
    EXPECT_EQ(env.state()(0), steps.f64(r0, "theta")) << where0;
    EXPECT_EQ(env.state()(1), steps.f64(r0, "theta_dot")) << where0;
    expect_observation_exact(obs, steps, r0, where0);

    for (std::size_t k = 1; k < ep_rows.size(); ++k) {
      const std::size_t r = ep_rows[k];
      const std::string where = "episode " + std::to_string(id) + " (" + episodes.text(e, "kind") +
                                ") t=" + std::to_string(steps.u64(r, "t"));
      Pendulum::Action a;
      a(0) = steps.f64(r, "action");
      const Pendulum::Result result = env.step(a);
      ++transitions;
      if (std::fabs(a(0)) > 2.0) ++saturated;
      if (std::fabs(steps.f64(r, "theta_dot")) == 8.0) ++clipped;

      const double d_th = std::fabs(env.state()(0) - steps.f64(r, "theta"));
      const double d_thd = std::fabs(env.state()(1) - steps.f64(r, "theta_dot"));
      const double d_rew = std::fabs(result.reward - steps.f64(r, "reward"));
      EXPECT_LE(d_th, state_tol) << where;
      EXPECT_LE(d_thd, state_tol) << where;
      EXPECT_LE(d_rew, reward_tol) << where;
      err.state = std::max({err.state, d_th, d_thd});
      err.reward = std::max(err.reward, d_rew);

      const char* names[3] = {"obs_cos", "obs_sin", "obs_theta_dot"};
      for (int i = 0; i < 3; ++i) {
        const float expected = steps.f32(r, names[i]);
        const double d = std::fabs(result.observation(i) - static_cast<double>(expected));
        // The observation must itself be a float32 value...
        EXPECT_EQ(result.observation(i), static_cast<double>(static_cast<float>(result.observation(i)))) << where;
        // ...equal to gymnasium's up to the rounding of a slightly different state.
        if (float32_actions) EXPECT_LE(d, 1e-6) << where << " " << names[i];
        else EXPECT_LE(d, f32_ulp(expected)) << where << " " << names[i];
        err.obs = std::max(err.obs, d);
        err.obs_ulps = std::max(err.obs_ulps, d / f32_ulp(expected));
      }
      EXPECT_EQ(result.terminated, steps.u64(r, "terminated") == 1) << where;
      EXPECT_EQ(result.truncated, steps.u64(r, "truncated") == 1) << where;
      if (result.truncated) ++truncations;
      EXPECT_EQ(env.elapsed_steps(), static_cast<int>(steps.u64(r, "t"))) << where;
    }
  }
  // The fixture exercises what the issue asks for.
  EXPECT_GE(transitions, 4000);
  EXPECT_GE(clipped, 100);
  EXPECT_GE(saturated, 500);
  EXPECT_GE(truncations, 15);
  EXPECT_GE(kinds.size(), 10u);

  std::printf(
      "[ replay  ] %d transitions; double actions: max |state diff| %.3g, max |reward diff| %.3g, "
      "max |obs diff| %.3g (%.3g float32 ulps)\n",
      transitions, f64_errors.state, f64_errors.reward, f64_errors.obs, f64_errors.obs_ulps);
  std::printf("[ replay  ] float32 actions: max |state diff| %.3g, max |reward diff| %.3g, max |obs diff| %.3g\n",
              f32_errors.state, f32_errors.reward, f32_errors.obs);
  ::testing::Test::RecordProperty("max_state_error_f64_actions", std::to_string(f64_errors.state));
  ::testing::Test::RecordProperty("max_reward_error_f64_actions", std::to_string(f64_errors.reward));
}

}  // namespace
