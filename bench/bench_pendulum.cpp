// SPDX-License-Identifier: MIT
// Pendulum step time (ns per step), with references measured in the same binary so the
// figure can be quoted as a ratio on a noisy machine:
//   BM_Reference_SinCos    one std::sin + std::cos pair on a changing argument (the
//                          transcendental core of a step);
//   BM_Reference_Pow2x3    three std::pow(x, 2.0) calls (what the NumPy-exact squares cost).
// Run: build/<dir>/bench/bench_pendulum --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>

#include "pggpm/envs/pendulum.hpp"

namespace {

using pggpm::envs::Pendulum;

void BM_PendulumStep(benchmark::State& state) {
  Pendulum env;
  env.reset(0);
  Pendulum::Action a;
  double u = 0.0;
  for (auto _ : state) {
    u = u > 2.5 ? -2.5 : u + 0.01;  // a changing action, some of it saturated
    a(0) = u;
    Pendulum::Result r = env.step(a);
    benchmark::DoNotOptimize(r);
    if (r.truncated) env.reset();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PendulumStep);

// The model-rollout hooks: reward of an observation + projection of a prediction.
void BM_PendulumRewardAndProject(benchmark::State& state) {
  Pendulum::Observation obs(0.6, 0.8, 1.0);
  Pendulum::Action a;
  a(0) = 1.0;
  for (auto _ : state) {
    obs(2) += 0.001;
    Pendulum::project_observation(obs);
    double r = Pendulum::reward(obs, a);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(obs);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PendulumRewardAndProject);

void BM_Reference_SinCos(benchmark::State& state) {
  double x = 0.3;
  for (auto _ : state) {
    x += 0.01;
    double s = std::sin(x);
    double c = std::cos(x);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(c);
    benchmark::DoNotOptimize(x);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Reference_SinCos);

void BM_Reference_Pow2x3(benchmark::State& state) {
  double x = 0.3, two = 2.0;
  for (auto _ : state) {
    x += 0.01;
    benchmark::DoNotOptimize(two);
    double p = std::pow(x, two) + std::pow(x + 1.0, two) + std::pow(x - 1.0, two);
    benchmark::DoNotOptimize(p);
    benchmark::DoNotOptimize(x);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Reference_Pow2x3);

}  // namespace
