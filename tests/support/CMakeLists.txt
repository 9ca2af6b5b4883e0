# SPDX-License-Identifier: MIT
# The shared test kit's own tests.
pggpm_add_test(test_support test_support.cpp)
