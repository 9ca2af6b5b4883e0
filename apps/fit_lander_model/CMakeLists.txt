# SPDX-License-Identifier: MIT
# The lander's model-accuracy measurement: needs the Box2D environments (PGGPM_BUILD_BOX2D).
if(TARGET pggpm::box2d_envs)
  pggpm_add_app(fit_lander_model main.cpp)
  target_link_libraries(fit_lander_model PRIVATE pggpm::box2d_envs)
endif()
