#pragma once
// Include FIRST in a test that proves code allocates nothing: it turns on Eigen's runtime
// malloc guard and keeps it live in Release. Eigen checks the guard with eigen_assert,
// which NDEBUG compiles out, so a guard test built without this checks nothing.
#ifdef EIGEN_CORE_MODULE_H
#error "no_malloc.hpp must be included before any Eigen header"
#endif
#undef NDEBUG
#define EIGEN_RUNTIME_NO_MALLOC
#include <Eigen/Core>

namespace pggpm::testing {

/// Forbids Eigen heap allocations for its lifetime.
struct NoMallocScope {
  NoMallocScope() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(true); }
  NoMallocScope(const NoMallocScope&) = delete;
  NoMallocScope& operator=(const NoMallocScope&) = delete;
};

}  // namespace pggpm::testing
