# SPDX-License-Identifier: MIT
pggpm_add_test(test_envs_pendulum test_pendulum.cpp)
pggpm_add_test(test_envs_pendulum_replay test_pendulum_replay.cpp)
pggpm_add_test(test_envs_pendulum_no_malloc test_pendulum_no_malloc.cpp)
pggpm_add_test(test_envs_mountain_car test_mountain_car.cpp)
pggpm_add_test(test_envs_mountain_car_replay test_mountain_car_replay.cpp)
pggpm_add_test(test_envs_mountain_car_no_malloc test_mountain_car_no_malloc.cpp)
pggpm_add_test(test_envs_mountain_car_training test_mountain_car_training.cpp)

# The Box2D environments (pggpm::box2d_envs), when built.
if(TARGET pggpm::box2d_envs)
  pggpm_add_test(test_envs_lunar_lander test_lunar_lander.cpp)
  pggpm_add_test(test_envs_lunar_lander_reference test_lunar_lander_reference.cpp)
  target_link_libraries(test_envs_lunar_lander PRIVATE pggpm::box2d_envs)
  target_link_libraries(test_envs_lunar_lander_reference PRIVATE pggpm::box2d_envs)
  pggpm_add_test(test_envs_lunar_lander_training test_lunar_lander_training.cpp)
  target_link_libraries(test_envs_lunar_lander_training PRIVATE pggpm::box2d_envs)
endif()
