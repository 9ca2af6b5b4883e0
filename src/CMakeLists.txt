# SPDX-License-Identifier: MIT
# The compiled part of pggpm: the Box2D environments, one static library that links
# Box2D 2.4 (Debian's libbox2d-dev). The header-only core (pggpm::pggpm) never needs it.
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
