# SPDX-License-Identifier: MIT
pggpm_add_test(test_core_assert test_assert.cpp)
pggpm_add_test(test_core_rng test_rng.cpp)
pggpm_add_test(test_core_rng_numpy test_rng_numpy.cpp)
