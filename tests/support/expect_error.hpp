// SPDX-License-Identifier: MIT
#pragma once
// expect_error(f, {needles...}): `f()` must fail with a pggpm::Error whose message contains
// every needle (the check that bad input gets a message naming the problem).

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "pggpm/core/assert.hpp"

namespace pggpm::test {

template <class F>
void expect_error(F&& f, std::initializer_list<const char*> needles) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one containing '" << *needles.begin() << "'";
  } catch (const pggpm::Error& e) {
    for (const char* needle : needles) EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace pggpm::test
