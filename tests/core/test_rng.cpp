// SPDX-License-Identifier: MIT
// Pcg64's own properties: advance, spawn keys, below() and normal(). Its
// agreement with NumPy is test_rng_numpy.cpp (a recorded table).
#include "pggpm/core/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace {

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
