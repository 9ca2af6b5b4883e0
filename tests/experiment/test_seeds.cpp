// SPDX-License-Identifier: MIT
#include "pggpm/experiment/seeds.hpp"

#include <gtest/gtest.h>

namespace pggpm::experiment {
namespace {

using V = std::vector<std::uint64_t>;

TEST(Seeds, ListsRangesAndMixtures) {
  EXPECT_EQ(parse_seeds("7"), V({7}));
  EXPECT_EQ(parse_seeds("0-4"), V({0, 1, 2, 3, 4}));
  EXPECT_EQ(parse_seeds("1,3,5"), V({1, 3, 5}));
  EXPECT_EQ(parse_seeds(" 0-2 , 10, 20-21 "), V({0, 1, 2, 10, 20, 21}));
  EXPECT_EQ(parse_seeds("5-5"), V({5}));
  EXPECT_EQ(parse_seeds("9,2"), V({9, 2}));  // order kept
  EXPECT_EQ(parse_seeds("18446744073709551615"), V({18446744073709551615ull}));
}

TEST(Seeds, ALongListIsParsedAndADuplicateAtItsEndFound) {
  // 100000 seeds: a hash set per seed (the former pairwise scan took ~5e9 comparisons).
  const V all = parse_seeds("0-99999", 100000);
  ASSERT_EQ(all.size(), 100000u);
  EXPECT_EQ(all.back(), 99999u);
  try {
    parse_seeds("0-99998,5", 100000);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("seed 5 appears twice"), std::string::npos);
  }
}

TEST(Seeds, AHugeBadListIsNotEchoedWhole) {
  const std::string huge = std::string(100000, '1') + "x";
  try {
    parse_seeds(huge);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_LT(std::string(e.what()).size(), 400u) << e.what();
    EXPECT_NE(std::string(e.what()).find("(100001 characters)"), std::string::npos) << e.what();
  }
}

TEST(Seeds, ErrorsNameTheProblem) {
  auto message = [](const char* s) {
    try {
      parse_seeds(s, 100);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("").find("empty"), std::string::npos);
  EXPECT_NE(message("1,,2").find("empty seed"), std::string::npos);
  EXPECT_NE(message("1,").find("empty seed"), std::string::npos);
  EXPECT_NE(message("a").find("'a' is not a non-negative integer"), std::string::npos);
  EXPECT_NE(message("-3").find("empty seed"), std::string::npos);
  EXPECT_NE(message("1.5").find("'1.5'"), std::string::npos);
  EXPECT_NE(message("5-2").find("runs backwards"), std::string::npos);
  EXPECT_NE(message("1,2,1").find("seed 1 appears twice"), std::string::npos);
  EXPECT_NE(message("0-3,2").find("seed 2 appears twice"), std::string::npos);
  EXPECT_NE(message("0-1000").find("more than 100"), std::string::npos);
  EXPECT_NE(message("99999999999999999999").find("too large"), std::string::npos);
}

}  // namespace
}  // namespace pggpm::experiment
