pggpm_add_app(train_pendulum main.cpp)
# GCC 12 + Eigen 3.4 + AVX-512: a false -Wmaybe-uninitialized inside Eigen's float GEMM
# packing (see include/pggpm/nn/gemm.hpp).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(train_pendulum PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
