// SPDX-License-Identifier: MIT
#pragma once
// Counts every heap allocation of the program (operator new in all its forms), so a test
// can show that code makes none at all: Eigen's malloc guard sees only Eigen's own
// allocations. Include it in exactly ONE source file of a test program (it defines the
// replaceable global operators).
//
//   const long before = pggpm::test::allocation_count();
//   hot_path();
//   EXPECT_EQ(pggpm::test::allocation_count(), before);

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace pggpm::test {
namespace detail {
inline std::atomic<long> g_allocations{0};
inline void* aligned(std::size_t n, std::align_val_t a) {
  const std::size_t al = static_cast<std::size_t>(a);
  return std::aligned_alloc(al, (n + al - 1) / al * al);
}
}  // namespace detail

/// Heap allocations made through operator new since the program started.
inline long allocation_count() { return detail::g_allocations.load(); }

}  // namespace pggpm::test

// The replacements pair malloc/free themselves; GCC cannot see that through inlining and
// warns of a mismatch.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  ++pggpm::test::detail::g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  ++pggpm::test::detail::g_allocations;
  if (void* p = pggpm::test::detail::aligned(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++pggpm::test::detail::g_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  ++pggpm::test::detail::g_allocations;
  return pggpm::test::detail::aligned(n, a);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
