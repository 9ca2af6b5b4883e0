// SPDX-License-Identifier: MIT
#pragma once
// pggpm's version: the one place it is written. The top-level CMakeLists.txt reads the
// three numbers below into project(VERSION), and so into the installed package's
// pggpmConfigVersion.cmake; the consumer test checks that pggpm_VERSION and this header agree.

#define PGGPM_VERSION_MAJOR 0
#define PGGPM_VERSION_MINOR 1
#define PGGPM_VERSION_PATCH 0

#define PGGPM_VERSION_STR_(x) #x
#define PGGPM_VERSION_STR(x) PGGPM_VERSION_STR_(x)
#define PGGPM_VERSION_STRING             \
  PGGPM_VERSION_STR(PGGPM_VERSION_MAJOR) \
  "." PGGPM_VERSION_STR(PGGPM_VERSION_MINOR) "." PGGPM_VERSION_STR(PGGPM_VERSION_PATCH)

namespace pggpm {
inline constexpr const char* version_string() { return PGGPM_VERSION_STRING; }
}  // namespace pggpm
