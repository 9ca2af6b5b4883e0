# SPDX-License-Identifier: MIT
# A downstream project, as a user would write it. Built by the consumer.* ctest cases.
cmake_minimum_required(VERSION 3.16)
project(pggpm_consumer LANGUAGES CXX)

set(PGGPM_CONSUMER_MODE "find_package" CACHE STRING "find_package or add_subdirectory")
option(PGGPM_CONSUMER_BOX2D "Also build a program against pggpm::box2d_envs" OFF)
if(PGGPM_CONSUMER_MODE STREQUAL "find_package")
  find_package(pggpm CONFIG REQUIRED)
  # The core alone must not bring Box2D in.
  if(TARGET pggpm::box2d_envs OR TARGET box2d::box2d)
    message(FATAL_ERROR "find_package(pggpm) without components pulled in Box2D")
  endif()
  # Nor nlohmann_json: that is the experiment component's.
  if(TARGET nlohmann_json::nlohmann_json OR TARGET pggpm::experiment)
    message(FATAL_ERROR "find_package(pggpm) without components pulled in the experiment layer")
  endif()
  if(PGGPM_CONSUMER_BOX2D)
    find_package(pggpm CONFIG REQUIRED COMPONENTS box2d_envs)
  endif()
  find_package(pggpm CONFIG REQUIRED COMPONENTS experiment)
else()
  # A parent that already has Eigen3::Eigen: pggpm uses it and does not look again.
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  add_subdirectory(${PGGPM_SOURCE_DIR} pggpm)
  # As a subproject pggpm must not build its tests, apps or benchmarks.
  if(PGGPM_BUILD_TESTS OR PGGPM_BUILD_APPS OR PGGPM_BUILD_BENCHMARKS OR PGGPM_INSTALL)
    message(FATAL_ERROR "pggpm as a subproject turned on its tests/apps/benchmarks/install")
  endif()
endif()

# The version CMake reports (pggpmConfigVersion.cmake, or project() as a subproject) must be
# the one the headers report; main.cpp compares them.
if(NOT pggpm_VERSION MATCHES "^[0-9]+\\.[0-9]+\\.[0-9]+$")
  message(FATAL_ERROR "pggpm_VERSION is '${pggpm_VERSION}', not MAJOR.MINOR.PATCH")
endif()

add_executable(pggpm_consumer main.cpp)
target_compile_definitions(pggpm_consumer PRIVATE PGGPM_CONSUMER_CMAKE_VERSION="${pggpm_VERSION}")
set_target_properties(pggpm_consumer PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(pggpm_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(pggpm_consumer PRIVATE pggpm::pggpm)

# The Box2D environments: the program runs right after it is built (a failure fails the build).
if(PGGPM_CONSUMER_BOX2D)
  add_executable(pggpm_consumer_lander lander_main.cpp)
  set_target_properties(pggpm_consumer_lander PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_options(pggpm_consumer_lander PRIVATE -Wall -Wextra -Wpedantic -Werror)
  target_link_libraries(pggpm_consumer_lander PRIVATE pggpm::box2d_envs)
  add_custom_command(TARGET pggpm_consumer_lander POST_BUILD COMMAND pggpm_consumer_lander)
endif()

# The experiment layer (pggpm::experiment) is built against by examples/custom_plant (the
# ctest case examples.custom_plant); here it must be found, or defined as a subproject.
if(NOT TARGET pggpm::experiment)
  message(FATAL_ERROR "pggpm::experiment is missing (${PGGPM_CONSUMER_MODE})")
endif()
