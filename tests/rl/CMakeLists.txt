# SPDX-License-Identifier: MIT
pggpm_add_test(test_rl_ddpg test_ddpg.cpp)
pggpm_add_test(test_rl_ddpg_sb3_update test_ddpg_sb3_update.cpp)
pggpm_add_test(test_rl_td3 INTEGRATION test_td3.cpp)
pggpm_add_test(test_rl_replay_buffer test_replay_buffer.cpp)
pggpm_add_test(test_rl_noise test_noise.cpp)
pggpm_add_test(test_rl_no_malloc ALLOCATION test_no_malloc.cpp)
pggpm_add_test(test_rl_training_loop INTEGRATION test_training_loop.cpp)
add_subdirectory(model)
