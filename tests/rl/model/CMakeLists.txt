# SPDX-License-Identifier: MIT
# Tests of include/pggpm/rl/model/ (Algorithm 2's model part).
pggpm_add_test(test_rl_model_imaginary_rollout test_imaginary_rollout.cpp)
pggpm_add_test(test_rl_model_augmentation test_augmentation.cpp)
pggpm_add_test(test_rl_model_gp_rollout_model INTEGRATION test_gp_rollout_model.cpp)
pggpm_add_test(test_rl_model_no_malloc ALLOCATION test_no_malloc.cpp)
pggpm_add_test(test_rl_model_value_expansion test_value_expansion.cpp)
pggpm_add_test(test_rl_model_ensemble_model INTEGRATION test_ensemble_model.cpp)
pggpm_add_test(test_rl_model_accuracy test_model_accuracy.cpp)
