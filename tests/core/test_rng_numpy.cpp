// SPDX-License-Identifier: MIT
// pggpm::SeedSequence / Pcg64 against values recorded from NumPy 2.3.4
// (data/reference/numpy_pcg64.csv, written by tools/record_gymnasium_fixtures.py):
// the entropy pool, generate_state, the PCG64 state after seeding, the first 20 raw
// outputs, Generator.random() and Generator.uniform(-3, 7), for the seeds of
// golden_seeds.hpp. These are what gymnasium's np_random(seed) uses.
#include "pggpm/core/rng.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "csv_fixture.hpp"
#include "golden_seeds.hpp"

namespace {

using pggpm::test::CsvTable;

const CsvTable& table() {
  static const CsvTable t("numpy_pcg64.csv");
  return t;
}

std::set<std::uint64_t> seeds_in_fixture() {
  std::set<std::uint64_t> seeds;
  for (std::size_t i = 0; i < table().size(); ++i) seeds.insert(table().u64(i, "seed"));
  return seeds;
}

/// The rows of one field for one seed, ordered by index.
std::vector<std::size_t> rows_of(std::uint64_t seed, const std::string& field) {
  std::map<std::uint64_t, std::size_t> by_index;
  for (std::size_t i = 0; i < table().size(); ++i)
    if (table().u64(i, "seed") == seed && table().text(i, "field") == field) by_index[table().u64(i, "index")] = i;
  std::vector<std::size_t> rows;
  for (const auto& [index, row] : by_index) rows.push_back(row);
  return rows;
}

TEST(GymSeeding, FixtureCoversTheRequestedSeeds) {
  const std::set<std::uint64_t> seeds = seeds_in_fixture();
  for (std::uint64_t s : pggpm::test::kNumpyFixtureSeeds) EXPECT_EQ(seeds.count(s), 1u) << "seed " << s;
  EXPECT_EQ(seeds.size(), std::size(pggpm::test::kNumpyFixtureSeeds));
  for (std::uint64_t s : seeds) {
    EXPECT_EQ(rows_of(s, "pool_u32").size(), 4u);
    EXPECT_EQ(rows_of(s, "generate_state_u64").size(), 4u);
    EXPECT_EQ(rows_of(s, "next_u64").size(), 20u);
  }
}

TEST(GymSeeding, SeedSequencePoolMatchesNumpy) {
  for (std::uint64_t seed : seeds_in_fixture()) {
    const pggpm::SeedSequence seq(seed);
    const auto rows = rows_of(seed, "pool_u32");
    ASSERT_EQ(rows.size(), 4u);
    for (std::size_t i = 0; i < rows.size(); ++i)
      EXPECT_EQ(seq.pool()[i], table().u64(rows[i], "value")) << "seed " << seed << " word " << i;
  }
}

TEST(GymSeeding, SeedSequenceGenerateStateMatchesNumpy) {
  for (std::uint64_t seed : seeds_in_fixture()) {
    const pggpm::SeedSequence seq(seed);
    std::uint64_t words[4];
    seq.generate_state64(words, 4);
    const auto rows = rows_of(seed, "generate_state_u64");
    ASSERT_EQ(rows.size(), 4u);
    for (std::size_t i = 0; i < rows.size(); ++i)
      EXPECT_EQ(words[i], table().u64(rows[i], "value")) << "seed " << seed << " word " << i;
  }
}

TEST(GymSeeding, Pcg64StateAfterSeedingMatchesNumpy) {
  for (std::uint64_t seed : seeds_in_fixture()) {
    const pggpm::Pcg64 g(seed);
    std::uint64_t hi = 0, lo = 0;
    const auto state = rows_of(seed, "pcg_state_u128");
    ASSERT_EQ(state.size(), 1u);
    table().u128(state[0], "value", hi, lo);
    EXPECT_EQ(g.state_hi(), hi) << "seed " << seed;
    EXPECT_EQ(g.state_lo(), lo) << "seed " << seed;
    const auto inc = rows_of(seed, "pcg_inc_u128");
    ASSERT_EQ(inc.size(), 1u);
    table().u128(inc[0], "value", hi, lo);
    EXPECT_EQ(g.inc_hi(), hi) << "seed " << seed;
    EXPECT_EQ(g.inc_lo(), lo) << "seed " << seed;
  }
}

TEST(GymSeeding, Pcg64RawOutputsMatchNumpyRandomRaw) {
  for (std::uint64_t seed : seeds_in_fixture()) {
    pggpm::Pcg64 g(seed);
    const auto rows = rows_of(seed, "next_u64");
    ASSERT_EQ(rows.size(), 20u);
    for (std::size_t i = 0; i < rows.size(); ++i)
      EXPECT_EQ(g.next_u64(), table().u64(rows[i], "value")) << "seed " << seed << " draw " << i;
  }
}

TEST(GymSeeding, NextDoubleMatchesGeneratorRandom) {
  for (std::uint64_t seed : seeds_in_fixture()) {
    pggpm::Pcg64 g(seed);
    const auto rows = rows_of(seed, "next_double");
    ASSERT_EQ(rows.size(), 5u);
    for (std::size_t i = 0; i < rows.size(); ++i)
      EXPECT_EQ(g.next_double(), table().f64(rows[i], "value")) << "seed " << seed << " draw " << i;
  }
}

TEST(GymSeeding, UniformMatchesGeneratorUniformBitForBit) {
  for (std::uint64_t seed : seeds_in_fixture()) {
    pggpm::Pcg64 g(seed);
    const auto rows = rows_of(seed, "uniform_m3_7");
    ASSERT_EQ(rows.size(), 5u);
    for (std::size_t i = 0; i < rows.size(); ++i)
      EXPECT_EQ(g.uniform(-3.0, 7.0), table().f64(rows[i], "value"))
          << "seed " << seed << " draw " << i
          << ": if only the last bit differs, the compiler fused (hi - lo) * u + lo into an FMA "
             "(GCC contracts by default; NumPy's C code does not)";
  }
}

}  // namespace
