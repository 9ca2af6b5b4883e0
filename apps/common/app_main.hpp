// SPDX-License-Identifier: MIT
#pragma once
// The one main() wrapper of every app: runs the app's body and turns whatever escapes it
// into one line "<app>: <message>" on stderr and an exit code, so no app ends in
// std::terminate (exit 134) on bad input:
//   std::invalid_argument   bad flags, configuration or input files     exit 2
//   std::bad_alloc          "out of memory" (a size the machine cannot hold)  exit 1
//   any other exception     pggpm::Error, I/O failures                   exit 1
// CLI11's own parse errors are handled by the body (CLI11_PARSE), which knows its App.
//
//   int main(int argc, char** argv) { return pggpm::apps::run_main("my_app", argc, argv, body); }

#include <cstdio>
#include <exception>
#include <new>
#include <stdexcept>

namespace pggpm::apps {

inline constexpr int kExitBadInput = 2;
inline constexpr int kExitFailure = 1;

template <class Body>
int run_main(const char* app, int argc, char** argv, Body&& body) {
  try {
    return body(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", app, e.what());
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory (a configured size is larger than this machine can hold)\n", app);
    return kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", app, e.what());
    return kExitFailure;
  } catch (...) {
    std::fprintf(stderr, "%s: unknown error\n", app);
    return kExitFailure;
  }
}

}  // namespace pggpm::apps
