pggpm_add_test(test_nn_mlp test_mlp.cpp)
pggpm_add_test(test_nn_adam test_adam.cpp)
pggpm_add_test(test_nn_no_malloc test_no_malloc.cpp)
# GCC 12 + Eigen 3.4 + AVX-512: a false -Wmaybe-uninitialized inside Eigen's float GEMM
# packing (see include/pggpm/nn/gemm.hpp).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_nn_mlp PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
  target_compile_options(test_nn_adam PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
  target_compile_options(test_nn_no_malloc PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
