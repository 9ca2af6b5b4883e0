# SPDX-License-Identifier: MIT
# Bare-metal images for QEMU's mps2-an386 (Cortex-M4F). Configure with
# cmake/toolchains/arm-none-eabi-cortex-m4.cmake; embedded/CMakeLists.txt does it from
# ctest and passes:
#   PGGPM_SOURCE_DIR        the repository (for include/)
#   PGGPM_POLICY_HEADER_DIR the directory of pendulum_policy.h (pggpm_export_c's output)
#   PGGPM_OBSERVATIONS      the recorded observations (float32)
cmake_minimum_required(VERSION 3.16)
project(pggpm_cortex_m4 CXX)

foreach(v PGGPM_SOURCE_DIR PGGPM_POLICY_HEADER_DIR PGGPM_OBSERVATIONS)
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

pggpm_m4_image(heap_probe heap_probe.cpp)
set_target_properties(heap_probe PROPERTIES EXCLUDE_FROM_ALL ON)
