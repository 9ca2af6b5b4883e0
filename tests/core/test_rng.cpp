// Pcg64 / SeedSequence against values recorded from NumPy 2.x (reference/facts.md §1.8);
// the helper in tests/envs replays a larger recorded table.
#include "pggpm/core/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace {

TEST(Pcg64, SeedZeroStateMatchesNumpy) {
  pggpm::Pcg64 g(0);
  EXPECT_EQ(g.state_hi(), 0x1aa1b5345996452dull);
  EXPECT_EQ(g.state_lo(), 0x09585eb7a69561e3ull);
  EXPECT_EQ(g.inc_hi(), 0x418ddadb3af71a82ull);
  EXPECT_EQ(g.inc_lo(), 0x588133bc447873a9ull);
}

TEST(Pcg64, FirstRawOutputsMatchNumpy) {
  pggpm::Pcg64 g0(0), g1(1), g42(42);
  EXPECT_EQ(g0.next_u64(), 0xa30febcfd9c2825full);
  EXPECT_EQ(g0.next_u64(), 0x4510bdf882d9d721ull);
  EXPECT_EQ(g1.next_u64(), 0x8306bdf37922e4ffull);
  EXPECT_EQ(g1.next_u64(), 0xf35196bbc152a866ull);
  EXPECT_EQ(g42.next_u64(), 0xc621fbcd16d92688ull);
  EXPECT_EQ(g42.next_u64(), 0x705a5661a791ffc1ull);
}

TEST(Pcg64, UniformMatchesGymnasiumPendulumResets) {
  const double pi = 3.14159265358979323846;
  pggpm::Pcg64 g(0);
  EXPECT_EQ(g.uniform(-pi, pi), 0.86055566142468631);
  EXPECT_EQ(g.uniform(-1.0, 1.0), -0.46042657247225938);
  pggpm::Pcg64 h(42);
  EXPECT_EQ(h.uniform(-pi, pi), 1.7213166190998059);
  EXPECT_EQ(h.uniform(-1.0, 1.0), -0.12224312049589536);
  EXPECT_EQ(h.uniform(-pi, pi), 2.2531371815723604);
  EXPECT_EQ(h.uniform(-1.0, 1.0), 0.39473605811872781);
}

TEST(Pcg64, AdvanceEqualsStepping) {
  pggpm::Pcg64 a(7), b(7);
  for (int i = 0; i < 12345; ++i) a.next_u64();
  b.advance(12345);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.next_u64(), b.next_u64());
}

TEST(Pcg64, SpawnKeysGiveDistinctStreams) {
  std::set<std::uint64_t> first;
  first.insert(pggpm::Pcg64(5).next_u64());
  for (std::uint32_t k = 0; k < 8; ++k) first.insert(pggpm::Pcg64(5, {k}).next_u64());
  EXPECT_EQ(first.size(), 9u);
}

TEST(Pcg64, SaveLoadRestoresTheStreamExactly) {
  pggpm::Pcg64 g(99);
  for (int i = 0; i < 10; ++i) g.next_u64();
  pggpm::io::BinaryWriter w("RNG_", 1);
  g.save(w);
  const std::string rec = w.finish();
  pggpm::Pcg64 h(1);
  pggpm::io::BinaryReader r(rec, "RNG_", 1, "rng");
  h.load(r);
  r.expect_end();
  EXPECT_EQ(g, h);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(g.next_u64(), h.next_u64());
}

TEST(Pcg64, BelowIsInRangeAndUnbiased) {
  pggpm::Pcg64 g(3);
  const int n = 7, draws = 70000;
  int counts[n] = {};
  for (int i = 0; i < draws; ++i) {
    const auto v = g.below(n);
    ASSERT_LT(v, static_cast<std::uint64_t>(n));
    ++counts[v];
  }
  // Chi-square with 6 degrees of freedom; 22.46 is the 0.999 quantile.
  double chi2 = 0;
  for (int c : counts) chi2 += (c - draws / double(n)) * (c - draws / double(n)) / (draws / double(n));
  EXPECT_LT(chi2, 22.46);
}

TEST(Pcg64, NormalHasUnitMomentsAndIsFinite) {
  pggpm::Pcg64 g(11);
  const int draws = 200000;
  double s = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < draws; ++i) {
    const double z = g.normal();
    ASSERT_TRUE(std::isfinite(z));
    s += z;
    s2 += z * z;
    s4 += z * z * z * z;
  }
  EXPECT_NEAR(s / draws, 0.0, 0.01);
  EXPECT_NEAR(s2 / draws, 1.0, 0.015);
  EXPECT_NEAR(s4 / draws, 3.0, 0.08);
}

}  // namespace
