# SPDX-License-Identifier: MIT
# The compiled part of pggpm.
#
# pggpm::box2d_envs: the Box2D environments, one static library that links Box2D 2.4
# (Debian's libbox2d-dev), when PGGPM_BUILD_BOX2D. The header-only core (pggpm::pggpm)
# never needs it.
if(PGGPM_BUILD_BOX2D)
  add_library(pggpm_box2d_envs envs/lunar_lander.cpp)
  add_library(pggpm::box2d_envs ALIAS pggpm_box2d_envs)
  set_target_properties(pggpm_box2d_envs PROPERTIES EXPORT_NAME box2d_envs POSITION_INDEPENDENT_CODE ON)
  target_compile_features(pggpm_box2d_envs PUBLIC cxx_std_17)
  # Box2D stays private: its headers are not part of the interface (envs/lunar_lander.hpp
  # forward-declares what it needs), a static consumer still links it.
  target_link_libraries(pggpm_box2d_envs PUBLIC pggpm::pggpm PRIVATE box2d::box2d $<BUILD_INTERFACE:pggpm_build_flags>)

  if(PGGPM_INSTALL)
    install(TARGETS pggpm_box2d_envs EXPORT pggpmBox2dEnvsTargets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(EXPORT pggpmBox2dEnvsTargets NAMESPACE pggpm::
            DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pggpm)
  endif()
endif()

# pggpm::prebuilt_loops: rl::TrainingLoop<Env, float> for Pendulum, the mountain car and
# (with Box2D) the lander, compiled once (include/pggpm/rl/prebuilt_loops.hpp). A program
# that links it compiles none of them itself: the integration tests and train_pendulum do.
# Built only when something links it; not installed.
add_library(pggpm_prebuilt_loops STATIC EXCLUDE_FROM_ALL prebuilt/training_loop_pendulum.cpp
                                                       prebuilt/training_loop_mountain_car.cpp)
add_library(pggpm::prebuilt_loops ALIAS pggpm_prebuilt_loops)
target_compile_definitions(pggpm_prebuilt_loops PUBLIC PGGPM_PREBUILT_LOOPS=1)
target_link_libraries(pggpm_prebuilt_loops PUBLIC pggpm::pggpm PRIVATE pggpm_build_flags)
if(TARGET pggpm_box2d_envs)
  target_sources(pggpm_prebuilt_loops PRIVATE prebuilt/training_loop_lunar_lander.cpp)
  target_compile_definitions(pggpm_prebuilt_loops PUBLIC PGGPM_PREBUILT_LANDER_LOOP=1)
  target_link_libraries(pggpm_prebuilt_loops PUBLIC pggpm_box2d_envs)
endif()
