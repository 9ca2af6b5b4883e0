# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.16)

# The version is written once, in include/pggpm/version.hpp.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/pggpm/version.hpp _pggpm_version_lines
     REGEX "^#define PGGPM_VERSION_(MAJOR|MINOR|PATCH) [0-9]+$")
foreach(_part MAJOR MINOR PATCH)
  if(NOT _pggpm_version_lines MATCHES "PGGPM_VERSION_${_part} ([0-9]+)")
    message(FATAL_ERROR "pggpm: no PGGPM_VERSION_${_part} in include/pggpm/version.hpp")
  endif()
  set(_pggpm_version_${_part} ${CMAKE_MATCH_1})
endforeach()

project(pggpm
  VERSION ${_pggpm_version_MAJOR}.${_pggpm_version_MINOR}.${_pggpm_version_PATCH}
  DESCRIPTION "Policy Gradient with Gaussian Process Modelling: sparse online GP models + DDPG in C++17"
  LANGUAGES CXX)

# Tests, apps, benchmarks and install rules are on only when pggpm is the top-level
# project; as a subproject it adds nothing but its targets and sets no global flags.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(PGGPM_IS_TOP_LEVEL ON)
else()
  set(PGGPM_IS_TOP_LEVEL OFF)
  # The parent sees the version as find_package would report it.
  set(pggpm_VERSION ${PROJECT_VERSION} PARENT_SCOPE)
endif()

option(PGGPM_BUILD_TESTS      "Build the googletest suite"          ${PGGPM_IS_TOP_LEVEL})
option(PGGPM_BUILD_APPS       "Build the command-line apps"         ${PGGPM_IS_TOP_LEVEL})
option(PGGPM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PGGPM_IS_TOP_LEVEL})
# The sanitizer presets: only the unit test programs (tests/CMakeLists.txt, pggpm_add_test),
# without the packaging and deployment checks.
option(PGGPM_UNIT_TESTS_ONLY  "Build only the unit test programs"   OFF)
option(PGGPM_INSTALL          "Generate the install rules"          ${PGGPM_IS_TOP_LEVEL})
option(PGGPM_NATIVE           "Compile our own targets with -march=native" ${PGGPM_IS_TOP_LEVEL})
option(PGGPM_WERROR           "Warnings are errors in our own targets" ${PGGPM_IS_TOP_LEVEL})

include(GNUInstallDirs)
# Eigen 3.4: a parent project that already provides Eigen3::Eigen keeps its own.
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 NO_MODULE QUIET)
  if(NOT Eigen3_FOUND)
    message(FATAL_ERROR
      "pggpm needs Eigen 3.4 or newer (its CMake package, Eigen3Config.cmake) and did not "
      "find it. Install it (Debian: apt-get install libeigen3-dev, or tools/setup.sh) or "
      "point CMake at it with -DEigen3_DIR=<dir holding Eigen3Config.cmake>.")
  endif()
endif()

# LBFGSpp (header-only, on Eigen): the optimiser of gp/hyperparameter_fit.hpp. Its headers
# (LBFGSB.h, LBFGSpp/) are searched like any include; a cross build that does not find
# them still builds everything that does not include that header.
find_path(PGGPM_LBFGSPP_INCLUDE_DIR LBFGSB.h DOC "directory holding LBFGSpp's LBFGSB.h")
if(NOT PGGPM_LBFGSPP_INCLUDE_DIR AND NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR
    "pggpm needs LBFGSpp (its LBFGSB.h) and did not find it. Install it (Debian: apt-get "
    "install liblbfgspp-dev, or tools/setup.sh) or point CMake at it with "
    "-DPGGPM_LBFGSPP_INCLUDE_DIR=<dir holding LBFGSB.h>.")
endif()

# ---------------------------------------------------------------------------------------
# The library: header-only, INTERFACE, the same name in-tree and installed.
add_library(pggpm INTERFACE)
add_library(pggpm::pggpm ALIAS pggpm)
target_compile_features(pggpm INTERFACE cxx_std_17)
target_include_directories(pggpm INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pggpm INTERFACE Eigen3::Eigen)
if(PGGPM_LBFGSPP_INCLUDE_DIR)
  target_include_directories(pggpm SYSTEM INTERFACE $<BUILD_INTERFACE:${PGGPM_LBFGSPP_INCLUDE_DIR}>)
endif()

# The experiment layer (include/pggpm/experiment/: runs over seeds, their directory, CSV,
# summary and checkpoints): pggpm::experiment adds nlohmann_json and Threads; the core
# pggpm::pggpm stays Eigen-only. The tests and apps need it; a user build without
# nlohmann_json simply has no experiment target.
find_package(Threads QUIET)
if(PGGPM_BUILD_TESTS OR PGGPM_BUILD_APPS)
  find_package(nlohmann_json 3.11 REQUIRED)
  find_package(Threads REQUIRED)
else()
  find_package(nlohmann_json 3.11 QUIET)
endif()
if(nlohmann_json_FOUND AND Threads_FOUND)
  add_library(pggpm_experiment INTERFACE)
  add_library(pggpm::experiment ALIAS pggpm_experiment)
  set_target_properties(pggpm_experiment PROPERTIES EXPORT_NAME experiment)
  target_link_libraries(pggpm_experiment INTERFACE pggpm nlohmann_json::nlohmann_json Threads::Threads)
endif()

# ---------------------------------------------------------------------------------------
# Flags for our own executables only (never attached to the exported target).
add_library(pggpm_build_flags INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(pggpm_build_flags INTERFACE -Wall -Wextra -Wpedantic)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 at -O3 with AVX-512 reports false (maybe-)uninitialized values and array
    # bounds inside Eigen 3.4's packet kernels (GEMM packing; a fixed-size vector copied into
    # a dynamic column). They are inlined into our code, so the system-header exemption
    # misses them.
    target_compile_options(pggpm_build_flags INTERFACE
      -Wno-maybe-uninitialized -Wno-uninitialized -Wno-array-bounds)
  endif()
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # googletest's TYPED_TEST_SUITE(name, types) leaves its variadic argument empty.
    target_compile_options(pggpm_build_flags INTERFACE -Wno-gnu-zero-variadic-macro-arguments)
  endif()
  if(PGGPM_WERROR)
    target_compile_options(pggpm_build_flags INTERFACE -Werror)
  endif()
  if(PGGPM_NATIVE)
    target_compile_options(pggpm_build_flags INTERFACE -march=native)
  endif()
endif()

# The compiled part (src/): pggpm::box2d_envs, the Box2D environments, built when Box2D
# 2.4 is found (the core stays header-only and never links Box2D), and
# pggpm::prebuilt_loops, the common training loops compiled once for the programs that
# link it.
find_package(box2d 2.4 CONFIG QUIET)
option(PGGPM_BUILD_BOX2D "Build pggpm::box2d_envs (the Box2D environments, src/)" ${box2d_FOUND})
if(PGGPM_BUILD_BOX2D)
  find_package(box2d 2.4 CONFIG REQUIRED)
endif()
add_subdirectory(src)

# The Python package's compiled module (python/, pggpm._core): on by default only where a
# Python with its headers and nanobind is found (`pip install .` turns it on through
# pyproject.toml); the C++ library, its tests and apps never need Python.
set(_pggpm_python_default OFF)
if(PGGPM_IS_TOP_LEVEL AND NOT CMAKE_CROSSCOMPILING AND NOT DEFINED PGGPM_BUILD_PYTHON)
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                    OUTPUT_VARIABLE _pggpm_nanobind_dir OUTPUT_STRIP_TRAILING_WHITESPACE
                    RESULT_VARIABLE _pggpm_nanobind_rc ERROR_QUIET)
    if(_pggpm_nanobind_rc EQUAL 0 AND EXISTS "${_pggpm_nanobind_dir}")
      set(_pggpm_python_default ON)
    endif()
  endif()
endif()
option(PGGPM_BUILD_PYTHON "Build the Python package's module pggpm._core (python/; needs nanobind)"
       ${_pggpm_python_default})
if(PGGPM_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(PGGPM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PGGPM_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING AND NOT PGGPM_UNIT_TESTS_ONLY)
  add_subdirectory(embedded)  # the deployment path: C header exporter, C and Cortex-M4 checks
endif()
if(PGGPM_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(PGGPM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Every public header compiles on its own, under our warnings (part of the test build;
# the sanitizer builds turn it off: it only compiles).
option(PGGPM_HEADER_CHECK "Build pggpm_headers_selfcontained (each public header alone)" ${PGGPM_BUILD_TESTS})
if(PGGPM_BUILD_TESTS AND PGGPM_HEADER_CHECK)
  include(cmake/pggpmHeaderCheck.cmake)
  pggpm_add_header_check(pggpm_headers_selfcontained ${CMAKE_CURRENT_SOURCE_DIR}/include
                         pggpm::pggpm pggpm::experiment pggpm_build_flags)
endif()

# ---------------------------------------------------------------------------------------
if(PGGPM_INSTALL)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/pggpm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS pggpm EXPORT pggpmTargets)
  install(EXPORT pggpmTargets NAMESPACE pggpm::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pggpm)
  # Component experiment (pggpm::experiment): its own export set, so the core package
  # never looks for nlohmann_json.
  if(TARGET pggpm_experiment)
    install(TARGETS pggpm_experiment EXPORT pggpmExperimentTargets)
    install(EXPORT pggpmExperimentTargets NAMESPACE pggpm::
            DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pggpm)
  endif()
  configure_package_config_file(cmake/pggpmConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/pggpmConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pggpm)
  # The core is header-only; the compiled box2d_envs archive ties the package to this
  # architecture when it is installed too.
  set(_pggpm_arch_independent ARCH_INDEPENDENT)
  if(PGGPM_BUILD_BOX2D)
    set(_pggpm_arch_independent "")
  endif()
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pggpmConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ${_pggpm_arch_independent})
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pggpmConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/pggpmConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pggpm)
endif()
