# Tests of rl/imaginary_rollout.hpp and rl/gp_acceleration.hpp (Algorithm 2's model part).
pggpm_add_test(test_rl_model_imaginary_rollout test_imaginary_rollout.cpp)
pggpm_add_test(test_rl_model_gp_acceleration test_gp_acceleration.cpp)
pggpm_add_test(test_rl_model_no_malloc test_rl_model_no_malloc.cpp)
if(EXISTS ${PROJECT_SOURCE_DIR}/include/pggpm/gp/dynamics_model.hpp AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_gp_dynamics_adapter.cpp)
  pggpm_add_test(test_rl_model_gp_dynamics_adapter test_gp_dynamics_adapter.cpp)
endif()
