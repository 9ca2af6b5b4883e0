# SPDX-License-Identifier: MIT
# The Python package's compiled module, pggpm._core (nanobind). Built by `pip install .`
# through scikit-build-core (pyproject.toml), which installs it next to python/pggpm/.
find_package(Python 3.9 COMPONENTS Interpreter Development.Module NumPy REQUIRED)
if(NOT nanobind_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_DIR RESULT_VARIABLE _pggpm_nb_rc)
endif()
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_core NB_STATIC NOMINSIZE
  src/module.cpp src/envs.cpp src/gp.cpp src/transition_reward_gp.cpp src/policy.cpp
  src/train.cpp src/train_pendulum.cpp src/train_mountain_car.cpp src/train_lunar_lander.cpp)
# pggpm.train's training loops: the library's compiled copies (src/prebuilt/), position
# independent to go into the module.
set_target_properties(pggpm_prebuilt_loops PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(_core PRIVATE pggpm::pggpm pggpm::prebuilt_loops Python::NumPy)
# The same code generation as the C++ build (GP predictions agree bit for bit with it).
if(PGGPM_NATIVE)
  target_compile_options(_core PRIVATE -march=native)
endif()
if(PGGPM_BUILD_BOX2D)
  target_link_libraries(_core PRIVATE pggpm::box2d_envs)
  target_compile_definitions(_core PRIVATE PGGPM_HAVE_BOX2D)
endif()
install(TARGETS _core LIBRARY DESTINATION pggpm)
