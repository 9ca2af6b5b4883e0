// SPDX-License-Identifier: MIT
#pragma once
// Whether this test binary runs under AddressSanitizer, for GCC (__SANITIZE_ADDRESS__) and
// Clang (__has_feature): PGGPM_TEST_UNDER_ASAN is 1 or 0.
//
//   if (PGGPM_TEST_UNDER_ASAN) GTEST_SKIP() << "why";

#if defined(__SANITIZE_ADDRESS__)
#define PGGPM_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PGGPM_TEST_UNDER_ASAN 1
#endif
#endif
#ifndef PGGPM_TEST_UNDER_ASAN
#define PGGPM_TEST_UNDER_ASAN 0
#endif
