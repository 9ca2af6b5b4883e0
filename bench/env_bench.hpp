// SPDX-License-Identifier: MIT
#pragma once
// What the environment benchmarks share (bench_lunar_lander.cpp, bench_mountain_car.cpp):
//   BM_SeededReset<Env>        one env.reset(seed), a new seed each time;
//   BM_Reference_Memcpy64KiB   copying 64 KiB, the same-run reference (a plain
//                              memory-bandwidth figure) the environments' times are quoted
//                              against (docs/measurements.md).
// A program registers them, e.g.
//   using pggpm::bench::BM_SeededReset;  // BENCHMARK_TEMPLATE takes an unqualified name
//   BENCHMARK_TEMPLATE(BM_SeededReset, Env)->Name("BM_EnvReset");
//   BENCHMARK(pggpm::bench::BM_Reference_Memcpy64KiB)->Name("BM_Reference_Memcpy64KiB");

#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstring>
#include <vector>

namespace pggpm::bench {

template <class Env>
void BM_SeededReset(benchmark::State& state) {
  Env env;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    typename Env::Observation obs = env.reset(seed++);
    benchmark::DoNotOptimize(obs);
  }
  state.SetItemsProcessed(state.iterations());
}

inline void BM_Reference_Memcpy64KiB(benchmark::State& state) {
  std::vector<char> from(64 * 1024, 1), to(64 * 1024);
  for (auto _ : state) {
    std::memcpy(to.data(), from.data(), from.size());
    benchmark::DoNotOptimize(to.data());
    benchmark::ClobberMemory();
    from[0] = static_cast<char>(from[0] + 1);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(from.size()));
}

}  // namespace pggpm::bench
