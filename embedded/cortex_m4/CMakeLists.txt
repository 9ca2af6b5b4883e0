# SPDX-License-Identifier: MIT
# Bare-metal images for QEMU's mps2-an386 (Cortex-M4F). Configure with
# cmake/toolchains/arm-none-eabi-cortex-m4.cmake; embedded/CMakeLists.txt does it from
# ctest and passes:
#   PGGPM_SOURCE_DIR        the repository (for include/)
#   PGGPM_POLICY_HEADER_DIR the directory of pendulum_policy.h (pggpm_export_c's output)
#   PGGPM_OBSERVATIONS      the recorded observations (float32)
#   PGGPM_TRANSITIONS       the recorded transitions (float32, embedded/gp_check.hpp)
#   PGGPM_EIGEN_INCLUDE_DIR Eigen's headers (the GP; the policy image does not use them)
# Images: policy (the 64-64 policy alone) and policy_gp (the policy and the transition GP).
cmake_minimum_required(VERSION 3.16)
project(pggpm_cortex_m4 CXX)

foreach(v PGGPM_SOURCE_DIR PGGPM_POLICY_HEADER_DIR PGGPM_OBSERVATIONS PGGPM_TRANSITIONS PGGPM_EIGEN_INCLUDE_DIR)
  if(NOT ${v})
    message(FATAL_ERROR "embedded/cortex_m4: set ${v}")
  endif()
endforeach()

set(PGGPM_M4_OPTIMIZE -O2 CACHE STRING "optimisation flag of the images")
set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
# No heap: every allocation entry point becomes an undefined __wrap_ symbol, and nothing
# provides _sbrk, so anything that allocates fails to link.
set(_no_heap -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=free
             -Wl,--wrap=_malloc_r -Wl,--wrap=_calloc_r -Wl,--wrap=_realloc_r -Wl,--wrap=_free_r)

function(pggpm_m4_image name)
  add_executable(${name} ${ARGN} startup.cpp)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${_ld})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_compile_options(${name} PRIVATE ${PGGPM_M4_OPTIMIZE} -Wall -Wextra -Wpedantic -Werror -ffunction-sections -fdata-sections)
  target_include_directories(${name} PRIVATE ${PGGPM_SOURCE_DIR}/include ${PGGPM_POLICY_HEADER_DIR}
                                             ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -T${_ld} -Wl,--gc-sections -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map
                                      ${_no_heap})
endfunction()

pggpm_m4_image(policy main.cpp)
target_compile_definitions(policy PRIVATE PGGPM_OBSERVATIONS_FILE="${PGGPM_OBSERVATIONS}")
set_property(SOURCE main.cpp APPEND PROPERTY OBJECT_DEPENDS ${PGGPM_OBSERVATIONS}
                                                          ${PGGPM_POLICY_HEADER_DIR}/pendulum_policy.h)

# The same program, then the transition GP (gp.cpp): Eigen on the target, failed checks
# without stdio (core/assert.hpp's PGGPM_NO_STDIO), and the same no-heap link. Eigen's
# vector kernels (triangular solve, symmetric product, rank update) declare a temporary
# that falls back to malloc above EIGEN_STACK_ALLOCATION_LIMIT, or always where there is
# no alloca: here alloca is the compiler's and the limit the whole address space, so the
# compiler drops the heap branch. The GP passes its own contiguous buffers, so the
# temporary is not even used; if it were, it would hold at most budget + 1 floats on the
# stack (the image measures its stack).
pggpm_m4_image(policy_gp main.cpp gp.cpp)
target_include_directories(policy_gp SYSTEM PRIVATE ${PGGPM_EIGEN_INCLUDE_DIR})
target_include_directories(policy_gp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(policy_gp PRIVATE PGGPM_M4_GP PGGPM_NO_STDIO EIGEN_NO_IO EIGEN_ALLOCA=__builtin_alloca
                                             EIGEN_STACK_ALLOCATION_LIMIT=0xFFFFFFFFu
                                             PGGPM_OBSERVATIONS_FILE="${PGGPM_OBSERVATIONS}"
                                             PGGPM_TRANSITIONS_FILE="${PGGPM_TRANSITIONS}")
set_property(SOURCE gp.cpp APPEND PROPERTY OBJECT_DEPENDS ${PGGPM_TRANSITIONS})
# The GP's solves and products need more than the policy's 2 KiB of stack (it prints
# what it used).
target_link_options(policy_gp PRIVATE -Wl,--defsym=STACK_SIZE=4096)

pggpm_m4_image(heap_probe heap_probe.cpp)
set_target_properties(heap_probe PROPERTIES EXCLUDE_FROM_ALL ON)
