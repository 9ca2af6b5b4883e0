pggpm_add_test(test_gp_kernel test_kernel.cpp)
pggpm_add_test(test_gp_sparse_online_gp test_sparse_online_gp.cpp)
pggpm_add_test(test_gp_dynamics_model test_dynamics_model.cpp)
pggpm_add_test(test_gp_no_malloc test_no_malloc.cpp)
# GCC 12 + Eigen 3.4 + AVX-512 at -O3: false -Wmaybe-uninitialized and -Warray-bounds
# inside Eigen's packet intrinsics (see include/pggpm/nn/gemm.hpp); the latter when a
# fixed 4-vector meets a dynamic expression.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  foreach(t test_gp_kernel test_gp_sparse_online_gp test_gp_dynamics_model test_gp_no_malloc)
    target_compile_options(${t} PRIVATE -Wno-maybe-uninitialized -Wno-array-bounds)
  endforeach()
endif()
