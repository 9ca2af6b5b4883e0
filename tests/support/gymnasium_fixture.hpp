// SPDX-License-Identifier: MIT
#pragma once
// The tests every gymnasium-exact environment shares (Pendulum, MountainCarContinuous):
// replays of the fixtures tools/record_gymnasium_fixtures.py records into data/reference/
// (their columns: data/reference/README.md), and the seeding and checkpoint properties of
// the environment contract (envs/environment.hpp).
//
// An environment takes part through a Spec, a struct of static members:
//
//   using Env = ...;                       the environment
//   using Options = ...;                   its reset options struct
//   static constexpr std::array<const char*, S> kStateColumns;        env.state() columns
//   static constexpr std::array<const char*, O> kObservationColumns;  observation columns
//   static Options options(const CsvTable& t, std::size_t row);       reset options of a row
//   static std::string environment_key(const CsvTable& episodes, std::size_t row);
//       episodes with equal keys were recorded one after another on one environment object
//       (so an unseeded reset continues the previous episode's stream)
//   static Env make(const CsvTable& episodes, std::size_t row);       that environment
//   static bool start(Env& env, const CsvTable& episodes, std::size_t row);
//       after the reset: replaces the state if the row asks (set_state); true if it did
//   static Tolerance tolerance(const CsvTable& episodes, std::size_t row);
//   static void count(const CsvTable& steps, std::size_t row, ReplayStats& stats);
//       tallies what the fixture exercises, into stats.counts
//   static typename Env::Action action_at(int t);  a deterministic action sequence
//                                                  (the seeding and checkpoint tests)
//   static typename Env::Action idle_action();     an action under which an episode never
//                                                  terminates (the time-limit test)
//
// A test program runs the shared suite with PGGPM_GYMNASIUM_ENVIRONMENT_TESTS(Name, Spec);
// at namespace scope.
//
// Resets are compared exactly (state and observation); episodes within the Spec's
// tolerance, observation entries always float32 values, flags and step counts exactly.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "csv_fixture.hpp"
#include "pggpm/core/assert.hpp"
#include "pggpm/io/binary.hpp"

namespace pggpm::test::gymnasium {

/// One float32 unit in the last place at x.
inline double f32_ulp(float x) {
  const float a = std::fabs(x);
  return static_cast<double>(std::nextafter(a, INFINITY) - a);
}

/// How close a replayed episode must come: absolute state and reward differences, and an
/// observation entry within max(observation_abs, observation_ulps float32 ulps). All zero:
/// bit for bit.
struct Tolerance {
  double state = 0;
  double reward = 0;
  double observation_abs = 0;
  double observation_ulps = 0;
};

/// What a replay met and the largest differences it saw (per tolerance class).
struct ReplayStats {
  struct Errors {
    double state = 0, reward = 0, observation = 0, observation_ulps = 0;
  };
  int transitions = 0, terminations = 0, truncations = 0;
  std::map<std::string, Errors> errors;  ///< by the episodes' action_dtype
  std::set<std::string> kinds;
  std::map<std::string, int> counts;  ///< the Spec's tallies

  void print(const char* name) const {
    std::printf("[ replay  ] %s: %d transitions, %d terminated, %d truncated\n", name, transitions, terminations,
                truncations);
    for (const auto& [dtype, e] : errors)
      std::printf("[ replay  ]   %s actions: max |state diff| %.3g, |reward diff| %.3g, |obs diff| %.3g (%.3g ulps)\n",
                  dtype.c_str(), e.state, e.reward, e.observation, e.observation_ulps);
    for (const auto& [what, n] : counts) std::printf("[ replay  ]   %s: %d\n", what.c_str(), n);
  }
};

template <class Spec, class Obs>
void expect_state_and_observation(const typename Spec::Env& env, const Obs& obs, const CsvTable& t, std::size_t row,
                                  const std::string& where) {
  const auto state = env.state();
  for (std::size_t i = 0; i < Spec::kStateColumns.size(); ++i)
    EXPECT_EQ(state(static_cast<Eigen::Index>(i)), t.f64(row, Spec::kStateColumns[i]))
        << where << " " << Spec::kStateColumns[i];
  for (std::size_t i = 0; i < Spec::kObservationColumns.size(); ++i)
    EXPECT_EQ(obs(static_cast<Eigen::Index>(i)), static_cast<double>(t.f32(row, Spec::kObservationColumns[i])))
        << where << " " << Spec::kObservationColumns[i];
}

/// Replays a resets file: per row `seed` (and `reset_index` if the file has it: 0 is
/// reset(seed), k > 0 the k-th following reset() continuing the stream) with the row's
/// options; state and observation exact. Returns the seeds met.
template <class Spec>
std::set<std::uint64_t> replay_resets(const std::string& file) {
  const CsvTable t(file);
  const bool continued = t.has("reset_index");
  typename Spec::Env env;
  std::set<std::uint64_t> seeds;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::uint64_t seed = t.u64(i, "seed");
    const std::uint64_t k = continued ? t.u64(i, "reset_index") : 0;
    seeds.insert(seed);
    const auto options = Spec::options(t, i);
    const auto obs = k == 0 ? env.reset(seed, options) : env.reset(std::nullopt, options);
    const std::string where = file + " seed " + std::to_string(seed) + " reset " + std::to_string(k);
    expect_state_and_observation<Spec>(env, obs, t, i, where);
    EXPECT_EQ(env.elapsed_steps(), 0) << where;
  }
  return seeds;
}

/// Replays a resets file and checks that it holds exactly the seeds 0 .. n − 1.
template <class Spec>
void expect_resets_of_seeds(const std::string& file, std::uint64_t n) {
  const std::set<std::uint64_t> seeds = replay_resets<Spec>(file);
  EXPECT_EQ(seeds.size(), n) << file;
  ASSERT_FALSE(seeds.empty()) << file;
  EXPECT_EQ(*seeds.rbegin(), n - 1) << file;
}

/// Replays `<episodes>` (one row per episode: `episode`, `kind`, `seed` (empty: reset()
/// continuing the stream), `steps`, `action_dtype`, and what the Spec reads) against
/// `<steps>` (per episode a reset row t = 0, then one row per transition: the action
/// columns, `reward`, the state and observation columns, `terminated`, `truncated`), in
/// file order. Returns what it met.
template <class Spec>
ReplayStats replay_episodes(const std::string& episodes_file, const std::string& steps_file) {
  using Env = typename Spec::Env;
  const CsvTable episodes(episodes_file);
  const CsvTable steps(steps_file);
  std::map<std::uint64_t, std::vector<std::size_t>> rows;  // each episode's rows, in file order
  for (std::size_t i = 0; i < steps.size(); ++i) rows[steps.u64(i, "episode")].push_back(i);

  std::map<std::string, Env> envs;
  ReplayStats stats;
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    const std::uint64_t id = episodes.u64(e, "episode");
    const std::string key = Spec::environment_key(episodes, e);
    auto it = envs.find(key);
    if (it == envs.end()) it = envs.emplace(key, Spec::make(episodes, e)).first;
    Env& env = it->second;
    const std::string kind = episodes.text(e, "kind");
    stats.kinds.insert(kind);
    const Tolerance tol = Spec::tolerance(episodes, e);
    ReplayStats::Errors& err = stats.errors[episodes.text(e, "action_dtype")];

    std::optional<std::uint64_t> seed;
    if (!episodes.empty(e, "seed")) seed = episodes.u64(e, "seed");
    auto obs = env.reset(seed, Spec::options(episodes, e));
    if (Spec::start(env, episodes, e)) obs = env.observation();

    const auto ep_rows = rows[id];
    EXPECT_EQ(ep_rows.size(), episodes.u64(e, "steps") + 1) << "episode " << id;
    if (ep_rows.empty()) continue;
    EXPECT_EQ(steps.u64(ep_rows[0], "t"), 0u) << "episode " << id;
    expect_state_and_observation<Spec>(env, obs, steps, ep_rows[0], "episode " + std::to_string(id) + " reset");

    for (std::size_t k = 1; k < ep_rows.size(); ++k) {
      const std::size_t r = ep_rows[k];
      const std::string where = "episode " + std::to_string(id) + " (" + kind + ") t=" + steps.text(r, "t");
      typename Env::Action a;
      for (Eigen::Index i = 0; i < a.size(); ++i) a(i) = steps.f64(r, Spec::kActionColumns[std::size_t(i)]);
      const auto result = env.step(a);
      ++stats.transitions;
      Spec::count(steps, r, stats);

      const auto state = env.state();
      for (std::size_t i = 0; i < Spec::kStateColumns.size(); ++i) {
        const double d = std::fabs(state(static_cast<Eigen::Index>(i)) - steps.f64(r, Spec::kStateColumns[i]));
        EXPECT_LE(d, tol.state) << where << " " << Spec::kStateColumns[i];
        err.state = std::max(err.state, d);
      }
      const double d_reward = std::fabs(result.reward - steps.f64(r, "reward"));
      EXPECT_LE(d_reward, tol.reward) << where << " reward";
      err.reward = std::max(err.reward, d_reward);
      for (std::size_t i = 0; i < Spec::kObservationColumns.size(); ++i) {
        const double got = result.observation(static_cast<Eigen::Index>(i));
        const float expected = steps.f32(r, Spec::kObservationColumns[i]);
        const double d = std::fabs(got - static_cast<double>(expected));
        // The observation must itself be a float32 value...
        EXPECT_EQ(got, static_cast<double>(static_cast<float>(got))) << where;
        // ...equal to gymnasium's within the tolerance.
        EXPECT_LE(d, std::max(tol.observation_abs, tol.observation_ulps * f32_ulp(expected)))
            << where << " " << Spec::kObservationColumns[i];
        err.observation = std::max(err.observation, d);
        err.observation_ulps = std::max(err.observation_ulps, d / f32_ulp(expected));
      }
      EXPECT_EQ(result.terminated, steps.u64(r, "terminated") == 1) << where;
      EXPECT_EQ(result.truncated, steps.u64(r, "truncated") == 1) << where;
      stats.terminations += result.terminated ? 1 : 0;
      stats.truncations += result.truncated ? 1 : 0;
      EXPECT_EQ(env.elapsed_steps(), static_cast<int>(steps.u64(r, "t"))) << where;
    }
  }
  return stats;
}

// ----------------------------------------------------------------------------------------
// The contract's seeding and checkpoint properties, as a typed test suite: a test program
// instantiates it with `INSTANTIATE_TYPED_TEST_SUITE_P(Name, GymnasiumEnvironment, Spec);`.
template <class Spec>
class GymnasiumEnvironment : public ::testing::Test {};

inline constexpr char kCheckpointTag[] = "GYMF";
/// The record env.save() writes.
template <class Env>
std::string checkpoint_of(const Env& env) {
  io::BinaryWriter w(kCheckpointTag, 1);
  env.save(w);
  return w.finish();
}
TYPED_TEST_SUITE_P(GymnasiumEnvironment);

TYPED_TEST_P(GymnasiumEnvironment, UnseededFirstResetIsDeterministicAndEqualsTheDefaultSeed) {
  using Env = typename TypeParam::Env;
  Env a, b, seeded;
  const auto first = a.reset();
  EXPECT_EQ(first, b.reset());
  EXPECT_EQ(first, seeded.reset(Env::kDefaultSeed));  // replayed against gymnasium's elsewhere
  EXPECT_EQ(a.state(), seeded.state());
}

TYPED_TEST_P(GymnasiumEnvironment, ReseedingRestartsTheStream) {
  typename TypeParam::Env env;
  env.reset(42);
  const auto first = env.state();
  env.reset();
  const auto second = env.state();
  EXPECT_NE(first, second);
  env.reset(42);
  EXPECT_EQ(env.state(), first);
  env.reset();
  EXPECT_EQ(env.state(), second);
}

TYPED_TEST_P(GymnasiumEnvironment, StepsDoNotConsumeTheGenerator) {
  typename TypeParam::Env a, b;
  a.reset(42);
  b.reset(42);
  for (int t = 0; t < 50; ++t) a.step(TypeParam::action_at(t));
  a.reset();
  b.reset();
  EXPECT_EQ(a.state(), b.state());
}

TYPED_TEST_P(GymnasiumEnvironment, SaveLoadRestoresEverythingBitForBit) {
  using Env = typename TypeParam::Env;
  Env env;
  env.reset(2024);
  for (int t = 0; t < 37; ++t) env.step(TypeParam::action_at(t));
  const std::string record = checkpoint_of(env);

  Env restored;
  io::BinaryReader r(record, kCheckpointTag, 1, "environment checkpoint");
  restored.load(r);
  r.expect_end();
  EXPECT_EQ(restored.state(), env.state());
  EXPECT_EQ(restored.elapsed_steps(), 37);
  EXPECT_TRUE(restored.rng() == env.rng());
  for (int t = 0; t < 300; ++t) {
    const auto a = env.step(TypeParam::action_at(t + 37));
    const auto b = restored.step(TypeParam::action_at(t + 37));
    ASSERT_EQ(a.observation, b.observation) << t;
    ASSERT_EQ(a.reward, b.reward) << t;
    ASSERT_EQ(a.terminated, b.terminated) << t;
    ASSERT_EQ(a.truncated, b.truncated) << t;
  }
  env.reset();
  restored.reset();
  EXPECT_EQ(restored.state(), env.state());
}

TYPED_TEST_P(GymnasiumEnvironment, LoadRejectsATruncatedRecordAndChangesNothing) {
  using Env = typename TypeParam::Env;
  Env env;
  env.reset(1);
  const auto before = env.state();
  io::BinaryWriter w(kCheckpointTag, 1);
  w.pod(10.0);
  w.pod(0.5);  // the rest is missing
  const std::string record = w.finish();
  io::BinaryReader r(record, kCheckpointTag, 1, "environment checkpoint");
  EXPECT_THROW(env.load(r), pggpm::Error);
  EXPECT_EQ(env.state(), before);
}

TYPED_TEST_P(GymnasiumEnvironment, TruncatesAtTheTimeLimitWithoutTerminating) {
  using Env = typename TypeParam::Env;
  Env env;
  env.reset(7);
  for (int t = 1; t <= Env::kMaxEpisodeSteps + 5; ++t) {
    const auto r = env.step(TypeParam::idle_action());
    EXPECT_FALSE(r.terminated) << t;
    EXPECT_EQ(r.truncated, t >= Env::kMaxEpisodeSteps) << t;  // and stays so, as gymnasium's TimeLimit
    EXPECT_EQ(env.elapsed_steps(), t);
  }
  env.reset();
  EXPECT_EQ(env.elapsed_steps(), 0);
  EXPECT_FALSE(env.step(TypeParam::idle_action()).truncated);
}

TYPED_TEST_P(GymnasiumEnvironment, NonFiniteActionsAreRejectedAndTheStateIsUntouched) {
  typename TypeParam::Env env;
  env.reset(5);
  env.step(TypeParam::action_at(3));
  const auto before = env.state();
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    typename TypeParam::Env::Action a = TypeParam::action_at(0);
    a(0) = bad;
    try {
      env.step(a);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const pggpm::Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("finite"), std::string::npos) << msg;
      EXPECT_TRUE(msg.find("nan") != std::string::npos || msg.find("inf") != std::string::npos) << msg;
    }
    EXPECT_EQ(env.state(), before);
    EXPECT_EQ(env.elapsed_steps(), 1);
  }
}

REGISTER_TYPED_TEST_SUITE_P(GymnasiumEnvironment, UnseededFirstResetIsDeterministicAndEqualsTheDefaultSeed,
                            ReseedingRestartsTheStream, StepsDoNotConsumeTheGenerator,
                            NonFiniteActionsAreRejectedAndTheStateIsUntouched, SaveLoadRestoresEverythingBitForBit,
                            LoadRejectsATruncatedRecordAndChangesNothing, TruncatesAtTheTimeLimitWithoutTerminating);

}  // namespace pggpm::test::gymnasium

/// Runs the shared suite for Spec (a type at global or anonymous-namespace scope), its tests
/// named Name/GymnasiumEnvironment/0.<test>: gtest instantiates a suite in the namespace
/// that declared it.
#define PGGPM_GYMNASIUM_ENVIRONMENT_TESTS(Name, Spec)                 \
  namespace pggpm::test::gymnasium {                                  \
  INSTANTIATE_TYPED_TEST_SUITE_P(Name, GymnasiumEnvironment, ::Spec); \
  }                                                                   \
  static_assert(true, "")
