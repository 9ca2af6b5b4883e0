#pragma once
// pggpm's version, kept in step with project(VERSION) in CMakeLists.txt.

#define PGGPM_VERSION_MAJOR 0
#define PGGPM_VERSION_MINOR 1
#define PGGPM_VERSION_PATCH 0
#define PGGPM_VERSION_STRING "0.1.0"

namespace pggpm {
inline constexpr const char* version_string() { return PGGPM_VERSION_STRING; }
}  // namespace pggpm
