pggpm_add_test(test_nn_mlp test_mlp.cpp)
pggpm_add_test(test_nn_adam test_adam.cpp)
pggpm_add_test(test_nn_no_malloc test_no_malloc.cpp)
pggpm_add_test(test_nn_frozen_policy test_frozen_policy.cpp)
# The embedded path (load a record, act) must build and run without exceptions.
pggpm_add_test(test_nn_frozen_policy_no_exceptions test_frozen_policy_no_exceptions.cpp)
target_compile_options(test_nn_frozen_policy_no_exceptions PRIVATE -fno-exceptions)
