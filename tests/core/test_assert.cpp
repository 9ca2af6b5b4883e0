// SPDX-License-Identifier: MIT
#include "pggpm/core/assert.hpp"

#include <gtest/gtest.h>

#include <csetjmp>
#include <string>

namespace {

TEST(Ensure, PassingCheckDoesNothing) {
  int evaluated = 0;
  PGGPM_ENSURE(++evaluated == 1, "never shown");
  EXPECT_EQ(evaluated, 1);
}

TEST(Ensure, FailingCheckThrowsWithFormattedMessage) {
  try {
    PGGPM_ENSURE(1 + 1 == 3, "length-scale must be > 0, got %g", -2.5);
    FAIL() << "no exception";
  } catch (const pggpm::Error& e) {
    EXPECT_EQ(std::string(e.what()), "length-scale must be > 0, got -2.5");
  }
}

std::jmp_buf g_jump;
std::string g_message;
void record_and_jump(const char*, int, const char* message) {
  g_message = message;
  std::longjmp(g_jump, 1);
}

TEST(Ensure, InstalledHandlerReceivesTheMessage) {
  const auto previous = pggpm::set_error_handler(&record_and_jump);
  if (setjmp(g_jump) == 0) {
    PGGPM_ENSURE(false, "dimension %d != %d", 3, 4);
    ADD_FAILURE() << "handler not called";
  }
  pggpm::set_error_handler(previous);
  EXPECT_EQ(g_message, "dimension 3 != 4");
}

}  // namespace
