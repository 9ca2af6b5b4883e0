# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# pggpm_add_test(<name> <sources...>): one googletest program, its cases discovered by ctest.
function(pggpm_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pggpm::pggpm pggpm_build_flags GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE PGGPM_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endfunction()

# The kit (support) and one folder per area of include/pggpm (rl/model is added by rl),
# each with its own CMakeLists.txt; a missing one is an error, not a smaller suite.
foreach(area support core io envs gp nn rl experiment apps python)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    message(FATAL_ERROR "tests/${area}/CMakeLists.txt is missing")
  endif()
  add_subdirectory(${area})
endforeach()

# Every class template instantiated over float/double and fixed/dynamic sizes.
pggpm_add_test(test_instantiation test_instantiation.cpp)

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

add_test(NAME consumer.add_subdirectory
  COMMAND ${CMAKE_CTEST_COMMAND}
    --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_BINARY_DIR}/consumer/add_subdirectory
    ${_consumer_generator_args}
    --build-options -DPGGPM_CONSUMER_MODE=add_subdirectory -DPGGPM_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                    -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DPGGPM_CONSUMER_BOX2D=${PGGPM_BUILD_BOX2D}
    --test-command pggpm_consumer)
