// SPDX-License-Identifier: MIT
#include "pggpm/experiment/job_runner.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "pggpm/core/rng.hpp"

namespace pggpm::experiment {
namespace {

// A pure function of the job index that does some work.
std::string work(std::size_t i) {
  Pcg64 rng(i);
  std::uint64_t x = 0;
  for (int k = 0; k < 20000 + static_cast<int>(i % 3) * 30000; ++k) x ^= rng.next_u64();
  return std::to_string(i) + ":" + std::to_string(x);
}

TEST(JobRunner, ResultsInIndexOrderWhateverTheJobCount) {
  const auto one = run_jobs<std::string>(13, 1, work);
  ASSERT_EQ(one.size(), 13u);
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one[i], work(i));
  EXPECT_EQ(run_jobs<std::string>(13, 2, work), one);
  EXPECT_EQ(run_jobs<std::string>(13, 5, work), one);
  EXPECT_EQ(run_jobs<std::string>(13, 64, work), one);
  EXPECT_EQ(run_jobs<std::string>(13, 0, work), one);
  EXPECT_TRUE(run_jobs<std::string>(0, 4, work).empty());
}

TEST(JobRunner, RethrowsTheLowestFailedJobAfterAllRan) {
  std::atomic<int> ran{0};
  auto job = [&ran](std::size_t i) -> int {
    ++ran;
    if (i == 3 || i == 7) throw std::runtime_error("job " + std::to_string(i) + " failed");
    return static_cast<int>(i);
  };
  try {
    run_jobs<int>(10, 3, job);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "job 3 failed");
  }
  EXPECT_EQ(ran.load(), 10);
}

}  // namespace
}  // namespace pggpm::experiment
