# SPDX-License-Identifier: MIT
# A project of your own on an installed pggpm (docs/custom-environment.md):
#   cmake -S examples/custom_plant -B build/custom_plant -DCMAKE_PREFIX_PATH=<pggpm prefix>
#   cmake --build build/custom_plant && build/custom_plant/custom_plant
cmake_minimum_required(VERSION 3.16)
# Training wants an optimised build: Release unless the build type is given (even empty).
if(NOT DEFINED CMAKE_BUILD_TYPE AND NOT DEFINED CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type")
endif()
project(custom_plant LANGUAGES CXX)

find_package(pggpm 0.1 CONFIG REQUIRED COMPONENTS experiment)

add_executable(custom_plant main.cpp)
target_compile_features(custom_plant PRIVATE cxx_std_17)
target_link_libraries(custom_plant PRIVATE pggpm::experiment)
