// SPDX-License-Identifier: MIT
#pragma once
// The environment benchmarks' same-run reference: copying 64 KiB, a plain memory-bandwidth
// figure the environments' times are quoted against (docs/measurements.md). A benchmark
// program registers it with BENCHMARK(pggpm::bench::BM_Reference_Memcpy64KiB).

#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstring>
#include <vector>

namespace pggpm::bench {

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
