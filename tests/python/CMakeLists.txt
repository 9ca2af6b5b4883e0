# SPDX-License-Identifier: MIT
# The C++ side of the Python package's cross-checks (python/tests/): not a ctest test,
# a program the pytest suite runs (tools/test.sh builds this tree first).
if(PGGPM_UNIT_TESTS_ONLY)
  return()
endif()
add_executable(pggpm_python_reference python_reference.cpp)
target_link_libraries(pggpm_python_reference PRIVATE pggpm::pggpm pggpm_build_flags)
