# SPDX-License-Identifier: MIT
# One translation unit per environment (env_<name>.cpp): each compiles the experiment runner
# for its environment, and they build in parallel.
pggpm_add_app(train_pendulum main.cpp env_pendulum.cpp env_lunar_lander.cpp env_mountain_car.cpp)
# Where tools/plot_learning_curves.py and the project's .venv live (the plot step).
target_compile_definitions(train_pendulum PRIVATE PGGPM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The training loops, compiled once for it and the integration tests (src/prebuilt/).
target_link_libraries(train_pendulum PRIVATE pggpm::prebuilt_loops)
# GCC 12 at -O3: a false -Wfree-nonheap-object on the std::vector copy in
# include/pggpm/experiment/summary.hpp percentile().
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(train_pendulum PRIVATE -Wno-free-nonheap-object)
endif()
# --env lunar_lander: the Box2D environments, when this build has them.
if(TARGET pggpm::box2d_envs)
  target_link_libraries(train_pendulum PRIVATE pggpm::box2d_envs)
  target_compile_definitions(train_pendulum PRIVATE PGGPM_HAVE_BOX2D=1)
endif()
