// SPDX-License-Identifier: MIT
// MountainCarContinuous step and reset times, with a reference measured in the same binary
// so the figures can be quoted as ratios on a noisy machine:
//   BM_MountainCarStep/float64   one step with a changing float64 action, part of it beyond
//                                ±1 (the NEP 50 emulation takes both paths); resets untimed;
//   BM_MountainCarStep/float32   the same with float32 actions;
//   BM_MountainCarReset          one seeded reset (a SeedSequence and PCG64 seeding, then
//                                one uniform draw);
//   BM_MountainCarHooks          transition_reward + terminal_observation + project_observation
//                                (what an imagined transition costs besides the model);
//   BM_Reference_Memcpy64KiB     copying 64 KiB (a plain memory-bandwidth reference, as in
//                                bench_lunar_lander.cpp; both from env_bench.hpp).
// Run: build/<dir>/bench/bench_mountain_car --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// gymnasium's figures for the same things, taken at the same time (both in CPU time):
//   .venv/bin/python tools/time_gymnasium.py --env mountain_car
#include <benchmark/benchmark.h>

#include <cstdint>

#include "env_bench.hpp"
#include "pggpm/envs/mountain_car.hpp"

namespace {

using pggpm::envs::MountainCarActionDtype;
using pggpm::envs::MountainCarContinuous;

void BM_MountainCarStep(benchmark::State& state, MountainCarActionDtype dtype) {
  MountainCarContinuous env(dtype);
  env.reset(0);
  MountainCarContinuous::Action a;
  double u = 0.0;
  for (auto _ : state) {
    u = u > 1.5 ? -1.5 : u + 0.01;  // a changing action, a third of it beyond ±1
    a(0) = u;
    MountainCarContinuous::Result r = env.step(a);
    benchmark::DoNotOptimize(r);
    if (r.terminated || r.truncated) env.reset();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_MountainCarStep, float64, MountainCarActionDtype::kFloat64);
BENCHMARK_CAPTURE(BM_MountainCarStep, float32, MountainCarActionDtype::kFloat32);

using pggpm::bench::BM_SeededReset;
BENCHMARK_TEMPLATE(BM_SeededReset, MountainCarContinuous)->Name("BM_MountainCarReset");

void BM_MountainCarHooks(benchmark::State& state) {
  MountainCarContinuous::Observation s(-0.5, 0.01), next(0.3, 0.02);
  MountainCarContinuous::Action a;
  a(0) = 0.7;
  for (auto _ : state) {
    next(0) = next(0) > 0.7 ? -1.3 : next(0) + 0.001;
    MountainCarContinuous::Observation projected = next;
    MountainCarContinuous::project_observation(projected);
    double r = MountainCarContinuous::transition_reward(s, a, projected);
    bool done = MountainCarContinuous::terminal_observation(projected);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(done);
    benchmark::DoNotOptimize(projected);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MountainCarHooks);

BENCHMARK(pggpm::bench::BM_Reference_Memcpy64KiB)->Name("BM_Reference_Memcpy64KiB");

}  // namespace
