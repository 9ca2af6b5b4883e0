// SPDX-License-Identifier: MIT
// LunarLander step and reset times, with a reference measured in the same binary so the
// figures can be quoted as ratios on a noisy machine:
//   BM_LunarLanderStep/random     one step with uniform random actions (gymnasium's usual
//                                 speed measurement), mostly free flight; resets untimed;
//   BM_LunarLanderStep/heuristic  one step under gymnasium's heuristic controller, which
//                                 lands (first contact near step 140 of about 225);
//   BM_LunarLanderReset           one seeded reset (a new Box2D world, terrain, lander, legs
//                                 and reset's own physics step);
//   BM_Reference_Memcpy64KiB      copying 64 KiB (a plain memory-bandwidth reference).
// Run: build/<dir>/bench/bench_lunar_lander --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// gymnasium's figures for the same three things, taken at the same time (both in CPU time):
//   .venv/bin/python tools/time_gymnasium.py --env lunar_lander
// perf: 80 % of a step is Box2D's b2RevoluteJoint::SolveVelocityConstraints (180 velocity
// iterations over the two leg joints, which gymnasium prescribes).
#include <benchmark/benchmark.h>

#include <cstdint>

#include "env_bench.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/envs/lunar_lander.hpp"

namespace {

using pggpm::envs::LunarLander;

void BM_LunarLanderStep(benchmark::State& state, bool heuristic) {
  LunarLander env;
  LunarLander::Observation obs = env.reset(0);
  pggpm::Pcg64 actions(1);
  std::uint64_t seed = 0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const LunarLander::Action a =
        heuristic ? LunarLander::heuristic(obs) : LunarLander::Action(actions.uniform(-1, 1), actions.uniform(-1, 1));
    const LunarLander::Result r = env.step(a);
    benchmark::DoNotOptimize(r);
    obs = r.observation;
    ++steps;
    if (r.done()) {
      state.PauseTiming();
      obs = env.reset(++seed);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(steps);
  state.counters["episodes"] = static_cast<double>(seed);
}
BENCHMARK_CAPTURE(BM_LunarLanderStep, random, false);
BENCHMARK_CAPTURE(BM_LunarLanderStep, heuristic, true);

using pggpm::bench::BM_SeededReset;
BENCHMARK_TEMPLATE(BM_SeededReset, LunarLander)->Name("BM_LunarLanderReset");

BENCHMARK(pggpm::bench::BM_Reference_Memcpy64KiB)->Name("BM_Reference_Memcpy64KiB");

}  // namespace
