pggpm_add_app(fit_pendulum_model main.cpp)
# GCC 12 + Eigen 3.4 + AVX-512: a false -Wmaybe-uninitialized inside Eigen's packet
# intrinsics (see include/pggpm/nn/gemm.hpp), and a false -Warray-bounds when a 3-vector is
# copied into a column of a dynamic matrix.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(fit_pendulum_model PRIVATE -Wno-maybe-uninitialized -Wno-array-bounds)
endif()
