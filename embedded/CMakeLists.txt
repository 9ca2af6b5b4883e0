# SPDX-License-Identifier: MIT
# The deployment path (docs/deployment.md): host tools and the checks that run the
# exported policy where it is meant to run.
#   pggpm_export_c            a policy record -> one self-contained C99 header
#   pggpm_record_observations the Pendulum observations the checks replay
#   pggpm_compare_actions     actions computed elsewhere vs this build's FrozenPolicy
#   pggpm_compare_gp          GP predictions computed elsewhere vs this build's library
# ctest:
#   embedded.export_c.longest_name  the longest accepted name: the whole header, compiled as C99
#   embedded.c_interface      the exported header compiled as C99 (-Wall -Werror), run on
#                             1000 recorded observations, compared with the library
#   embedded.cortex_m4.*      the bare-metal image built with arm-none-eabi-g++, run under
#                             qemu-system-arm -M mps2-an386, compared; a malloc call fails to link;
#                             policy_gp adds the transition GP (embedded/gp_check.hpp)
enable_language(C)

set(PGGPM_EMBEDDED_POLICY ${PROJECT_SOURCE_DIR}/data/embedded/pendulum_ddpg_64x64.pggpm)
set(PGGPM_EMBEDDED_OBSERVATIONS ${PROJECT_SOURCE_DIR}/data/embedded/pendulum_observations.f32)
# Largest relative difference accepted between an action computed on another target
# and this build's (docs/deployment.md says why the two are not bit for bit).
set(PGGPM_EMBEDDED_TOLERANCE 1e-6)
set(PGGPM_EMBEDDED_TRANSITIONS ${PROJECT_SOURCE_DIR}/data/embedded/pendulum_transitions.f32)
# Largest difference accepted between a GP prediction made on another target and this
# build's, relative to the output's scale (embedded/compare_gp.cpp; docs/deployment.md
# gives the measured differences this leaves room for).
set(PGGPM_EMBEDDED_GP_TOLERANCE 1e-4)

foreach(tool export_c record_observations compare_actions compare_gp)
  add_executable(pggpm_${tool} ${tool}.cpp)
  target_link_libraries(pggpm_${tool} PRIVATE pggpm::pggpm pggpm_build_flags)
endforeach()

# The header, regenerated whenever the record or the exporter changes.
set(_header_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(OUTPUT ${_header_dir}/pendulum_policy.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_header_dir}
  COMMAND pggpm_export_c ${PGGPM_EMBEDDED_POLICY} pendulum_policy ${_header_dir}/pendulum_policy.h
  DEPENDS pggpm_export_c ${PGGPM_EMBEDDED_POLICY}
  COMMENT "Exporting the 64-64 Pendulum policy as a C99 header")
add_custom_target(pggpm_pendulum_policy_header ALL DEPENDS ${_header_dir}/pendulum_policy.h)

# The C interface, from C.
add_executable(c_policy_check c_check/main.c ${_header_dir}/pendulum_policy.h)
target_include_directories(c_policy_check PRIVATE ${_header_dir})
set_target_properties(c_policy_check PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c_policy_check PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(c_policy_check PRIVATE m)

# The longest name the exporter accepts gives the whole header, and it compiles as C99.
add_test(NAME embedded.export_c.longest_name
  COMMAND ${CMAKE_COMMAND} -DEXPORT=$<TARGET_FILE:pggpm_export_c> -DCC=${CMAKE_C_COMPILER}
          -DPOLICY=${PGGPM_EMBEDDED_POLICY} -DREFERENCE=${_header_dir}/pendulum_policy.h -DREFERENCE_NAME=pendulum_policy
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/longest_name -P ${CMAKE_CURRENT_SOURCE_DIR}/check_export_name.cmake)

set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run_and_compare.cmake)
add_test(NAME embedded.c_interface
  COMMAND ${CMAKE_COMMAND} "-DRUN=$<TARGET_FILE:c_policy_check>;${PGGPM_EMBEDDED_OBSERVATIONS}"
          -DCOMPARE=$<TARGET_FILE:pggpm_compare_actions> -DPOLICY=${PGGPM_EMBEDDED_POLICY}
          -DOBSERVATIONS=${PGGPM_EMBEDDED_OBSERVATIONS} -DTOLERANCE=${PGGPM_EMBEDDED_TOLERANCE}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/c_interface.txt -P ${_run})

# The Cortex-M4F image: configured and built with the cross compiler at test time (so
# building the library never needs it), then run under qemu and compared.
set(_m4_build ${CMAKE_CURRENT_BINARY_DIR}/cortex_m4)
get_target_property(_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(_m4_args
  --build-generator ${CMAKE_GENERATOR}
  --build-options -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/toolchains/arm-none-eabi-cortex-m4.cmake
                  -DCMAKE_BUILD_TYPE=Release -DPGGPM_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                  -DPGGPM_POLICY_HEADER_DIR=${_header_dir} -DPGGPM_OBSERVATIONS=${PGGPM_EMBEDDED_OBSERVATIONS}
                  -DPGGPM_TRANSITIONS=${PGGPM_EMBEDDED_TRANSITIONS} -DPGGPM_EIGEN_INCLUDE_DIR=${_eigen_include})
if(CMAKE_MAKE_PROGRAM)
  list(PREPEND _m4_args --build-makeprogram ${CMAKE_MAKE_PROGRAM})
endif()
add_test(NAME embedded.cortex_m4.build
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/cortex_m4 ${_m4_build}
          --build-noclean ${_m4_args})
set_tests_properties(embedded.cortex_m4.build PROPERTIES FIXTURES_SETUP pggpm_m4_image)

add_test(NAME embedded.cortex_m4.policy
  COMMAND ${CMAKE_COMMAND}
          "-DRUN=qemu-system-arm;-M;mps2-an386;-nographic;-monitor;none;-serial;none;-semihosting;-icount;shift=0;-kernel;${_m4_build}/policy.elf"
          -DCOMPARE=$<TARGET_FILE:pggpm_compare_actions> -DPOLICY=${PGGPM_EMBEDDED_POLICY}
          -DOBSERVATIONS=${PGGPM_EMBEDDED_OBSERVATIONS} -DTOLERANCE=${PGGPM_EMBEDDED_TOLERANCE}
          -DOUT=${_m4_build}/policy.txt -DSIZE=arm-none-eabi-size -DELF=${_m4_build}/policy.elf -P ${_run})
set_tests_properties(embedded.cortex_m4.policy PROPERTIES FIXTURES_REQUIRED pggpm_m4_image TIMEOUT 120)

# The policy and the transition GP in one image: the same actions, and the GP's
# predictions against this build's library.
add_test(NAME embedded.cortex_m4.policy_gp
  COMMAND ${CMAKE_COMMAND}
          "-DRUN=qemu-system-arm;-M;mps2-an386;-nographic;-monitor;none;-serial;none;-semihosting;-icount;shift=0;-kernel;${_m4_build}/policy_gp.elf"
          -DCOMPARE=$<TARGET_FILE:pggpm_compare_actions> -DPOLICY=${PGGPM_EMBEDDED_POLICY}
          -DOBSERVATIONS=${PGGPM_EMBEDDED_OBSERVATIONS} -DTOLERANCE=${PGGPM_EMBEDDED_TOLERANCE}
          -DCOMPARE_GP=$<TARGET_FILE:pggpm_compare_gp> -DTRANSITIONS=${PGGPM_EMBEDDED_TRANSITIONS}
          -DGP_TOLERANCE=${PGGPM_EMBEDDED_GP_TOLERANCE}
          -DOUT=${_m4_build}/policy_gp.txt -DSIZE=arm-none-eabi-size -DELF=${_m4_build}/policy_gp.elf -P ${_run})
set_tests_properties(embedded.cortex_m4.policy_gp PROPERTIES FIXTURES_REQUIRED pggpm_m4_image TIMEOUT 120)

# A program that calls malloc must fail to link, naming the wrapped symbol.
add_test(NAME embedded.cortex_m4.malloc_fails_to_link
  COMMAND ${CMAKE_COMMAND} --build ${_m4_build} --target heap_probe)
set_tests_properties(embedded.cortex_m4.malloc_fails_to_link PROPERTIES FIXTURES_REQUIRED pggpm_m4_image
  PASS_REGULAR_EXPRESSION "undefined reference to `__wrap_malloc'")
