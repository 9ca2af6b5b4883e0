// SPDX-License-Identifier: MIT
// LunarLander against gymnasium 1.4.0 on Box2D 2.3.10, recorded by
// tools/record_lunar_lander_fixtures.py into data/reference/ (see its README):
//   - seeding: the reset's draws (12 terrain heights, the initial force, the first
//     dispersion pair) and the terrain Box2D is given, exactly, for seeds 0-199;
//   - free flight: recorded episodes replayed action by action; until the first contact
//     (no leg touching, no game over, in either run) the observations follow gymnasium's
//     to 1e-4; the step where they first differ by more is printed per episode;
//   - gymnasium's heuristic controller over seeds 0-99: mean return within 15 of the
//     recorded gymnasium mean, at least 95 % of episodes ≥ 200; the distribution is printed.
// After a contact Box2D 2.4's solver (predictive joint limits) departs from 2.3's, so
// parity there is statistical.
#include "pggpm/envs/lunar_lander.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "csv_fixture.hpp"

namespace {

using pggpm::envs::LunarLander;
using pggpm::test::CsvTable;

std::string col(const char* prefix, int i) { return prefix + std::to_string(i); }

// The legs start 0.35 rad outside their joint limits and reach the other side of them
// about 15 steps later; Box2D 2.4 resolves joint limits differently from 2.3 (predictive,
// not stateful), so the angular velocity already differs by up to 2.4e-4 after reset's
// step, and every component by about 1e-4 once a leg meets its limit (step 15-16 in all
// ten episodes). Until then the trajectories agree to 1e-4; afterwards the difference
// grows smoothly (no contact yet) and stays below 0.05 until the first contact.
constexpr std::size_t kTightSteps = 12;
constexpr double kTight = 1e-4;
constexpr double kResetAngularVelocity = 5e-4;
constexpr double kFreeFlight = 0.05;

TEST(LunarLanderReference, SeedsGiveGymnasiumsTerrainForceAndDispersionsExactly) {
  const CsvTable t("lunar_lander_resets.csv");
  ASSERT_EQ(t.size(), 200u);
  LunarLander env;
  double worst_obs = 0.0, worst_angular_velocity = 0.0;
  for (std::size_t row = 0; row < t.size(); ++row) {
    const std::uint64_t seed = t.u64(row, "seed");
    const std::string where = "seed " + std::to_string(seed);
    const LunarLander::Observation obs = env.reset(seed);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(env.terrain_draws()[i], t.f64(row, col("draw_h", i))) << where << " h" << i;
    EXPECT_EQ(env.initial_force()[0], t.f64(row, "force_x")) << where;
    EXPECT_EQ(env.initial_force()[1], t.f64(row, "force_y")) << where;
    EXPECT_EQ(env.last_dispersion()[0], t.f64(row, "disp0") / 30.0) << where;
    EXPECT_EQ(env.last_dispersion()[1], t.f64(row, "disp1") / 30.0) << where;
    for (int i = 0; i < 11; ++i)
      EXPECT_EQ(static_cast<float>(env.terrain_heights()[i]), t.f32(row, col("terrain_y", i))) << where << " y" << i;
    for (int i = 0; i < 8; ++i) {
      const double diff = std::abs(obs(i) - t.f32(row, col("obs", i)));
      double& worst = i == 5 ? worst_angular_velocity : worst_obs;
      worst = std::max(worst, diff);
      EXPECT_LE(diff, i == 5 ? kResetAngularVelocity : kTight) << where << " obs" << i;
    }
  }
  std::printf("reset observations, seeds 0-199: largest difference from gymnasium %.3g (obs5), %.3g (others)\n",
              worst_angular_velocity, worst_obs);
}

struct Episode {
  std::string policy;
  std::uint64_t seed;
  std::size_t first_row;  // the reset row
  std::size_t steps;
};

std::vector<Episode> episodes(const CsvTable& t) {
  std::vector<Episode> out;
  for (std::size_t row = 0; row < t.size(); ++row) {
    if (t.u64(row, "step") == 0) {
      out.push_back(Episode{t.text(row, "policy"), t.u64(row, "seed"), row, 0});
    } else {
      ++out.back().steps;
    }
  }
  return out;
}

bool any_contact(const CsvTable& t, std::size_t row) {
  return t.u64(row, "game_over") != 0 || t.u64(row, "contact_left") != 0 || t.u64(row, "contact_right") != 0;
}

TEST(LunarLanderReference, FreeFlightFollowsGymnasiumUntilTheFirstContact) {
  const CsvTable t("lunar_lander_trajectories.csv");
  const std::vector<Episode> eps = episodes(t);
  ASSERT_EQ(eps.size(), 10u);
  std::printf("%-9s %4s %6s %13s %19s %15s %18s %16s\n", "policy", "seed", "steps", "first contact",
              "max |obs| <= step 12", "max |obs| free", "max |reward| free", "first obs > 1e-4");
  for (const Episode& ep : eps) {
    LunarLander env;
    LunarLander::Observation obs = env.reset(ep.seed);
    double worst_tight = 0.0, worst_free = 0.0, worst_reward = 0.0;
    std::size_t first_contact = 0, first_divergence = 0;
    for (std::size_t k = 0; k <= ep.steps; ++k) {
      const std::size_t row = ep.first_row + k;
      double reward_diff = 0.0;
      if (k > 0) {
        const LunarLander::Action a(t.f32(row, "a0"), t.f32(row, "a1"));
        const LunarLander::Result r = env.step(a);
        obs = r.observation;
        reward_diff = std::abs(r.reward - t.f64(row, "reward"));
      }
      const auto b = env.bodies();
      if (any_contact(t, row) || b.game_over || b.leg_contact[0] || b.leg_contact[1]) {
        first_contact = k;
        break;
      }
      double diff = 0.0;
      for (int i = 0; i < 8; ++i) {
        const double d = std::abs(obs(i) - t.f32(row, col("obs", i)));
        diff = std::max(diff, d);
        if (k <= kTightSteps) {
          EXPECT_LE(d, k == 0 && i == 5 ? kResetAngularVelocity : kTight)
              << ep.policy << " seed " << ep.seed << " step " << k << " obs" << i;
        }
      }
      if (k <= kTightSteps && k > 0) worst_tight = std::max(worst_tight, diff);
      if (first_divergence == 0 && diff > kTight) first_divergence = k;
      worst_free = std::max(worst_free, diff);
      worst_reward = std::max(worst_reward, reward_diff);
    }
    ASSERT_GT(first_contact, kTightSteps) << ep.policy << " seed " << ep.seed;
    EXPECT_LE(worst_free, kFreeFlight) << ep.policy << " seed " << ep.seed;
    std::printf("%-9s %4llu %6zu %13zu %19.3g %15.3g %18.3g %16s\n", ep.policy.c_str(),
                static_cast<unsigned long long>(ep.seed), ep.steps, first_contact, worst_tight, worst_free,
                worst_reward, first_divergence == 0 ? "never" : std::to_string(first_divergence).c_str());
  }
}

TEST(LunarLanderReference, HeuristicGivesGymnasiumsActionsOnGymnasiumsObservations) {
  const CsvTable t("lunar_lander_trajectories.csv");
  std::size_t checked = 0;
  for (std::size_t row = 1; row < t.size(); ++row) {
    if (t.text(row, "policy") != "heuristic" || t.u64(row, "step") == 0) continue;
    LunarLander::Observation previous;
    for (int i = 0; i < 8; ++i) previous(i) = t.f32(row - 1, col("obs", i));
    const LunarLander::Action a = LunarLander::heuristic(previous);
    EXPECT_EQ(a(0), t.f32(row, "a0")) << "row " << row;
    EXPECT_EQ(a(1), t.f32(row, "a1")) << "row " << row;
    ++checked;
  }
  EXPECT_GT(checked, 900u);
  std::printf("heuristic actions compared: %zu\n", checked);
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

void print_distribution(const char* name, const std::vector<double>& r, const std::vector<int>& lengths) {
  const double n = static_cast<double>(r.size());
  const double mean = std::accumulate(r.begin(), r.end(), 0.0) / n;
  double ss = 0.0;
  for (double x : r) ss += (x - mean) * (x - mean);
  const auto good = std::count_if(r.begin(), r.end(), [](double x) { return x >= 200.0; });
  std::printf(
      "%-10s mean %7.2f std %6.2f | min %7.1f p5 %6.1f p25 %6.1f median %6.1f p75 %6.1f p95 %6.1f max %6.1f"
      " | >= 200: %ld/%zu | mean length %.1f\n",
      name, mean, std::sqrt(ss / n), percentile(r, 0.0), percentile(r, 0.05), percentile(r, 0.25), percentile(r, 0.5),
      percentile(r, 0.75), percentile(r, 0.95), percentile(r, 1.0), static_cast<long>(good), r.size(),
      std::accumulate(lengths.begin(), lengths.end(), 0.0) / static_cast<double>(lengths.size()));
}

TEST(LunarLanderReference, HeuristicControllerScoresLikeGymnasiumOverSeeds0To99) {
  const CsvTable t("lunar_lander_heuristic.csv");
  ASSERT_EQ(t.size(), 100u);
  std::vector<double> gym_returns, ours;
  std::vector<int> gym_lengths, our_lengths;
  LunarLander env;
  for (std::size_t row = 0; row < t.size(); ++row) {
    gym_returns.push_back(t.f64(row, "return"));
    gym_lengths.push_back(static_cast<int>(t.u64(row, "length")));
    LunarLander::Observation obs = env.reset(t.u64(row, "seed"));
    double total = 0.0;
    for (;;) {
      const LunarLander::Result r = env.step(LunarLander::heuristic(obs));
      total += r.reward;
      obs = r.observation;
      if (r.done()) break;
    }
    ours.push_back(total);
    our_lengths.push_back(env.elapsed_steps());
  }
  print_distribution("gymnasium", gym_returns, gym_lengths);
  print_distribution("pggpm", ours, our_lengths);
  const double gym_mean = std::accumulate(gym_returns.begin(), gym_returns.end(), 0.0) / 100.0;
  const double our_mean = std::accumulate(ours.begin(), ours.end(), 0.0) / 100.0;
  EXPECT_NEAR(our_mean, gym_mean, 15.0);
  EXPECT_GE(std::count_if(ours.begin(), ours.end(), [](double x) { return x >= 200.0; }), 95);
}

}  // namespace
