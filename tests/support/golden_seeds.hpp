// SPDX-License-Identifier: MIT
#pragma once
// The seeds of the recorded NumPy generator outputs, data/reference/numpy_pcg64.csv
// (RNG_SEEDS of tools/record_gymnasium_fixtures.py): small, large and edge-of-range
// 64-bit seeds, and gymnasium's documented seed 123.

#include <cstdint>

namespace pggpm::test {

inline constexpr std::uint64_t kNumpyFixtureSeeds[] = {
    0, 1, 42, (std::uint64_t{1} << 32) + 5, std::uint64_t{1} << 63, ~std::uint64_t{0}, 123};

}  // namespace pggpm::test
