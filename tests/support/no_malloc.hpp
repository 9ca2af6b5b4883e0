// SPDX-License-Identifier: MIT
#pragma once
// Include FIRST in a test that proves code allocates nothing: it turns on Eigen's runtime
// malloc guard and keeps it live in Release. Eigen checks the guard with eigen_assert,
// which NDEBUG compiles out, so a guard test built without this checks nothing.
//
//   { pggpm::test::NoMallocScope guard; hot_path(); }   any Eigen heap allocation aborts
//   PGGPM_EXPECT_MALLOC_GUARD_FIRES();                   proves the guard is live here
#ifdef EIGEN_CORE_MODULE_H
#error "no_malloc.hpp must be included before any Eigen header"
#endif
#undef NDEBUG
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>
#include <Eigen/Core>

namespace pggpm::test {

/// What Eigen prints when the guard fires (Eigen/src/Core/util/Memory.h). Death tests match
/// on it, so a test that dies for another reason fails.
inline constexpr char kMallocGuardMessage[] = "heap allocation is forbidden";

/// Forbids Eigen heap allocations for its lifetime.
struct NoMallocScope {
  NoMallocScope() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(true); }
  NoMallocScope(const NoMallocScope&) = delete;
  NoMallocScope& operator=(const NoMallocScope&) = delete;
};

/// Allocates through Eigen under the guard: aborts with kMallocGuardMessage when the guard
/// is live, returns normally when it is not.
inline void allocate_under_guard() {
  NoMallocScope guard;
  Eigen::VectorXd v(1000);
  v.setZero();
}

}  // namespace pggpm::test

/// Fails unless an Eigen allocation under NoMallocScope aborts with the guard's message in
/// this program (a guard compiled out by NDEBUG, or a death for another reason, fails).
#define PGGPM_EXPECT_MALLOC_GUARD_FIRES() \
  EXPECT_DEATH(::pggpm::test::allocate_under_guard(), ::pggpm::test::kMallocGuardMessage)
