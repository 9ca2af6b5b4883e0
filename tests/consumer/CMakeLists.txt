# A downstream project, as a user would write it. Built by the consumer.* ctest cases.
cmake_minimum_required(VERSION 3.16)
project(pggpm_consumer LANGUAGES CXX)

set(PGGPM_CONSUMER_MODE "find_package" CACHE STRING "find_package or add_subdirectory")
if(PGGPM_CONSUMER_MODE STREQUAL "find_package")
  find_package(pggpm CONFIG REQUIRED)
else()
  add_subdirectory(${PGGPM_SOURCE_DIR} pggpm)
  # As a subproject pggpm must not build its tests, apps or benchmarks.
  if(PGGPM_BUILD_TESTS OR PGGPM_BUILD_APPS OR PGGPM_BUILD_BENCHMARKS OR PGGPM_INSTALL)
    message(FATAL_ERROR "pggpm as a subproject turned on its tests/apps/benchmarks/install")
  endif()
endif()

add_executable(pggpm_consumer main.cpp)
set_target_properties(pggpm_consumer PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(pggpm_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(pggpm_consumer PRIVATE pggpm::pggpm)
