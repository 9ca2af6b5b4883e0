pggpm_add_test(test_nn_mlp test_mlp.cpp)
pggpm_add_test(test_nn_adam test_adam.cpp)
pggpm_add_test(test_nn_no_malloc test_no_malloc.cpp)
