# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# pggpm_add_test(<name> [INTEGRATION | ALLOCATION] <sources...>): one googletest program,
# its cases discovered by ctest and labelled "unit" or "integration" (ctest -L unit).
# Integration programs run whole training loops, the experiment runner or the apps' code:
# they are most of the suite's build, and PGGPM_UNIT_TESTS_ONLY leaves them out (the
# sanitizer presets, whose memory checks the unit programs and tools/fuzz.sh's loaders
# cover). Allocation programs are unit programs that check the hot paths allocate nothing
# (Eigen's malloc guard, tests/support/no_malloc.hpp): a property no sanitizer adds to, so
# builds with -fsanitize leave them out (they would be a fifth of such a build).
function(pggpm_add_test name)
  set(_sources ${ARGN})
  set(_label unit)
  if(ARGV1 STREQUAL "INTEGRATION")
    list(REMOVE_AT _sources 0)
    set(_label integration)
    if(PGGPM_UNIT_TESTS_ONLY)
      return()
    endif()
  elseif(ARGV1 STREQUAL "ALLOCATION")
    list(REMOVE_AT _sources 0)
    if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
      return()
    endif()
  endif()
  add_executable(${name} ${_sources})
  pggpm_test_settings(${name})
  if(_label STREQUAL "integration")
    # Their training loops come compiled (src/prebuilt/, include/pggpm/rl/prebuilt_loops.hpp).
    target_link_libraries(${name} PRIVATE pggpm::prebuilt_loops)
  endif()
  if(PGGPM_TEST_PCH)
    # A program whose sources include no_malloc.hpp (which must come before any Eigen
    # header) takes the header set that starts with it.
    set(_pch pggpm_test_pch)
    foreach(_source IN LISTS _sources)
      file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${_source} _text)
      if(_text MATCHES "#include \"no_malloc.hpp\"")
        set(_pch pggpm_test_pch_no_malloc)
      endif()
    endforeach()
    target_precompile_headers(${name} REUSE_FROM ${_pch})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600 LABELS ${_label})
endfunction()

# What every test program compiles and links with.
function(pggpm_test_settings target)
  target_link_libraries(${target} PRIVATE pggpm::pggpm pggpm_build_flags GTest::gtest GTest::gtest_main)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${target} PRIVATE PGGPM_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endfunction()

# pggpm_test_long_loops(<target>...): programs whose cases run long loops (minutes when
# unoptimised: every accepted mutation of a record, 10^5 GP updates) compile at -O1 in the
# build that compiles everything else at -O0 (the asan preset, whose compile time -O0
# halves). They then cannot reuse the precompiled header, which that build makes at -O0.
function(pggpm_test_long_loops)
  if(CMAKE_CXX_FLAGS MATCHES "(^| )-O0( |$)")
    foreach(_target IN LISTS ARGN)
      target_compile_options(${_target} PRIVATE -O1)
      set_target_properties(${_target} PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
    endforeach()
  endif()
endfunction()

# With Clang (the sanitizer builds), one precompiled header for all test programs
# (googletest and Eigen, tests/support/test_pch.hpp). The programs reuse it, so they must
# compile with the same flags; one that adds its own (-fno-exceptions, other -m options)
# sets DISABLE_PRECOMPILE_HEADERS. Off by default with GCC 12: there the same header made
# the test build a third slower in all, its longest files two to four times slower
# (docs/measurements.md §10).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(_pch_default ON)
else()
  set(_pch_default OFF)
endif()
option(PGGPM_TEST_PCH "Compile the test programs with a shared precompiled header" ${_pch_default})
if(PGGPM_TEST_PCH)
  foreach(_variant pggpm_test_pch pggpm_test_pch_no_malloc)
    add_library(${_variant} OBJECT support/pch_anchor.cpp)
    pggpm_test_settings(${_variant})
  endforeach()
  target_precompile_headers(pggpm_test_pch PRIVATE support/test_pch.hpp)
  target_precompile_headers(pggpm_test_pch_no_malloc PRIVATE support/no_malloc.hpp support/test_pch.hpp)
endif()

# The kit (support) and one folder per area of include/pggpm (rl/model is added by rl),
# each with its own CMakeLists.txt; a missing one is an error, not a smaller suite.
foreach(area support core io envs gp nn rl experiment apps python)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    message(FATAL_ERROR "tests/${area}/CMakeLists.txt is missing")
  endif()
  add_subdirectory(${area})
endforeach()

# Every class template instantiated over float/double and fixed/dynamic sizes.
pggpm_add_test(test_instantiation INTEGRATION test_instantiation.cpp)
# Its worth is that every member compiles, and its checks are to a tolerance: -O1, since
# optimising every member at -O3 took half of its compile time, the longest of any file in
# the build (docs/measurements.md §10).
if(TARGET test_instantiation AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(test_instantiation.cpp PROPERTIES COMPILE_OPTIONS -O1)
  set_target_properties(test_instantiation PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
endif()

# The packaging checks below build downstream projects: integration tests too.
if(PGGPM_UNIT_TESTS_ONLY)
  return()
endif()

# ---------------------------------------------------------------------------------------
# Consumers: a tiny program built against pggpm (1) through find_package against an
# install prefix inside the build tree and (2) through add_subdirectory.
set(_consumer_prefix ${CMAKE_BINARY_DIR}/consumer/prefix)
set(_consumer_generator_args --build-generator ${CMAKE_GENERATOR})
if(CMAKE_MAKE_PROGRAM)
  list(APPEND _consumer_generator_args --build-makeprogram ${CMAKE_MAKE_PROGRAM})
endif()

add_test(NAME consumer.install
  COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${_consumer_prefix})
set_tests_properties(consumer.install PROPERTIES FIXTURES_SETUP pggpm_installed)

add_test(NAME consumer.find_package
  COMMAND ${CMAKE_CTEST_COMMAND}
    --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_BINARY_DIR}/consumer/find_package
    ${_consumer_generator_args}
    --build-options -DCMAKE_PREFIX_PATH=${_consumer_prefix} -DPGGPM_CONSUMER_MODE=find_package
                    # The installed box2d_envs archive carries this build's instrumentation
                    # (the asan preset): the consumer links the same sanitizer runtimes.
                    "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                    -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DPGGPM_CONSUMER_BOX2D=${PGGPM_BUILD_BOX2D}
    --test-command pggpm_consumer)
set_tests_properties(consumer.find_package PROPERTIES FIXTURES_REQUIRED pggpm_installed)

# examples/custom_plant, a user's project on the experiment component, against the same
# install (unoptimised, as the consumers: it only has to build and run): one seed, two
# episodes of each algorithm.
add_test(NAME examples.custom_plant
  COMMAND ${CMAKE_CTEST_COMMAND}
    --build-and-test ${PROJECT_SOURCE_DIR}/examples/custom_plant ${CMAKE_BINARY_DIR}/examples/custom_plant
    ${_consumer_generator_args}
    --build-options -DCMAKE_PREFIX_PATH=${_consumer_prefix} -DCMAKE_BUILD_TYPE= "-DCMAKE_CXX_FLAGS=-Wall -Wextra -Werror"
                    "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}" -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    --test-command custom_plant ${CMAKE_BINARY_DIR}/examples/custom_plant/out 0 2)
add_test(NAME examples.custom_plant.clean
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_BINARY_DIR}/examples/custom_plant/out)
set_tests_properties(examples.custom_plant.clean PROPERTIES FIXTURES_SETUP custom_plant_clean)
set_tests_properties(examples.custom_plant PROPERTIES FIXTURES_REQUIRED "pggpm_installed;custom_plant_clean")

add_test(NAME consumer.add_subdirectory
  COMMAND ${CMAKE_CTEST_COMMAND}
    --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_BINARY_DIR}/consumer/add_subdirectory
    ${_consumer_generator_args}
    --build-options -DPGGPM_CONSUMER_MODE=add_subdirectory -DPGGPM_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                    -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DPGGPM_CONSUMER_BOX2D=${PGGPM_BUILD_BOX2D}
    --test-command pggpm_consumer)
