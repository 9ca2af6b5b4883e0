# Tests of rl/imaginary_rollout.hpp and rl/gp_acceleration.hpp (Algorithm 2's model part).
# Guarded: tests/apps/CMakeLists.txt adds this folder too until tests/CMakeLists.txt lists
# rl_model among its areas.
include_guard(GLOBAL)
pggpm_add_test(test_rl_model_imaginary_rollout test_imaginary_rollout.cpp)
pggpm_add_test(test_rl_model_gp_acceleration test_gp_acceleration.cpp)
pggpm_add_test(test_rl_model_no_malloc test_rl_model_no_malloc.cpp)
if(EXISTS ${PROJECT_SOURCE_DIR}/include/pggpm/gp/dynamics_model.hpp AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_gp_dynamics_adapter.cpp)
  pggpm_add_test(test_rl_model_gp_dynamics_adapter test_gp_dynamics_adapter.cpp)
endif()
# GCC 12 + Eigen 3.4 + AVX-512: a false -Wmaybe-uninitialized inside Eigen's float GEMM
# packing (see include/pggpm/nn/gemm.hpp), reached through rl/ddpg.hpp.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  foreach(t test_rl_model_imaginary_rollout test_rl_model_gp_acceleration test_rl_model_no_malloc
            test_rl_model_gp_dynamics_adapter)
    if(TARGET ${t})
      target_compile_options(${t} PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
    endif()
  endforeach()
endif()
