// SPDX-License-Identifier: MIT
#pragma once
// Checks.
//
//   PGGPM_ENSURE(cond, fmt, ...)  bad user input (wrong dimension, NaN action, invalid
//                                 configuration, corrupt file). Always on. By default it
//                                 throws pggpm::Error; where exceptions are disabled, or
//                                 when a handler is installed with set_error_handler, the
//                                 handler runs and the program aborts if it returns.
//   PGGPM_ASSERT(cond)            internal invariants; compiled out under NDEBUG.
//
// The message is formatted (printf-style) only when the check fails, so a passing check
// costs one branch and allocates nothing: checks may sit on hot paths.
// Expected numerical outcomes (a dependent sample, a full budget) are return values,
// never errors.
//
// PGGPM_NO_STDIO (defined for every translation unit of a target without C stdio, e.g.
// bare-metal firmware; embedded/cortex_m4 uses it): a failed check formats nothing and
// needs no C library: the handler receives the unformatted format string, and if there
// is none or it returns, the program stops on a trap instruction (__builtin_trap).

#include <cstdarg>
#include <cstdlib>
#ifndef PGGPM_NO_STDIO
#include <cstdio>
#include <string>
#endif

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define PGGPM_HAS_EXCEPTIONS 1
#include <stdexcept>
#else
#define PGGPM_HAS_EXCEPTIONS 0
#endif

namespace pggpm {

#if PGGPM_HAS_EXCEPTIONS
/// The one exception type the library throws (for bad input only).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
#endif

/// Called with the failed condition's location and message. It must not return
/// (throw, longjmp or abort); if it does, the library aborts.
using ErrorHandler = void (*)(const char* file, int line, const char* message);

namespace detail {
inline ErrorHandler& error_handler_slot() {
  static ErrorHandler handler = nullptr;
  return handler;
}
}  // namespace detail

/// Installs a process-wide handler for failed PGGPM_ENSURE checks (nullptr restores
/// the default). Returns the previous one.
inline ErrorHandler set_error_handler(ErrorHandler handler) {
  ErrorHandler previous = detail::error_handler_slot();
  detail::error_handler_slot() = handler;
  return previous;
}

namespace detail {

#if defined(__GNUC__)
#define PGGPM_DETAIL_PRINTF_FORMAT(fmt_index, first_arg) __attribute__((format(printf, fmt_index, first_arg)))
#else
#define PGGPM_DETAIL_PRINTF_FORMAT(fmt_index, first_arg)
#endif

// [[noreturn]] first: Clang accepts no [[...]] after an __attribute__.
#ifdef PGGPM_NO_STDIO
[[noreturn]] PGGPM_DETAIL_PRINTF_FORMAT(3, 4) inline void raise(const char* file, int line, const char* fmt, ...) {
  if (ErrorHandler handler = error_handler_slot()) handler(file, line, fmt);
  __builtin_trap();
}
#else
[[noreturn]] PGGPM_DETAIL_PRINTF_FORMAT(3, 4) inline void raise(const char* file, int line, const char* fmt, ...) {
  char buffer[1024];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof(buffer), fmt, args);
  va_end(args);
  if (ErrorHandler handler = error_handler_slot()) {
    handler(file, line, buffer);
    std::abort();
  }
#if PGGPM_HAS_EXCEPTIONS
  (void)file;
  (void)line;
  throw Error(buffer);
#else
  std::fprintf(stderr, "pggpm: %s (%s:%d)\n", buffer, file, line);
  std::abort();
#endif
}
#endif

}  // namespace detail
}  // namespace pggpm

#define PGGPM_ENSURE(cond, ...)                                           \
  do {                                                                    \
    if (!(cond)) ::pggpm::detail::raise(__FILE__, __LINE__, __VA_ARGS__); \
  } while (false)

#ifdef NDEBUG
#define PGGPM_ASSERT(cond) ((void)0)
#else
#define PGGPM_ASSERT(cond)                                                                       \
  do {                                                                                           \
    if (!(cond)) ::pggpm::detail::raise(__FILE__, __LINE__, "internal check failed: %s", #cond); \
  } while (false)
#endif
