# SPDX-License-Identifier: MIT
# cmake -DRUN=<command;args> -DCOMPARE=<pggpm_compare_actions> -DPOLICY=<record>
#       -DOBSERVATIONS=<f32> -DTOLERANCE=<rel> -DOUT=<file> [-DSIZE=<size tool> -DELF=<image>]
#       [-DCOMPARE_GP=<pggpm_compare_gp> -DTRANSITIONS=<f32> -DGP_TOLERANCE=<rel>]
#       -P run_and_compare.cmake
# Runs RUN (its stdout and stderr to OUT: qemu writes semihosting output to stderr; 60 s
# at most), requires exit 0, then checks OUT's actions with COMPARE (and its GP
# predictions with COMPARE_GP); prints the run's other lines (checksums, counts,
# measurements) and the image's sizes.
execute_process(COMMAND ${RUN} OUTPUT_FILE ${OUT} ERROR_FILE ${OUT} RESULT_VARIABLE rc TIMEOUT 60)
file(STRINGS ${OUT} summary REGEX "^([^ag]|g[^ ])")
foreach(line IN LISTS summary)
  message(STATUS "${line}")
endforeach()
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "run failed (${rc}): ${RUN}")
endif()
execute_process(COMMAND ${COMPARE} ${POLICY} ${OBSERVATIONS} ${OUT} ${TOLERANCE} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "actions differ from the library's (see above)")
endif()
if(COMPARE_GP)
  execute_process(COMMAND ${COMPARE_GP} ${TRANSITIONS} ${OUT} ${GP_TOLERANCE} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "GP predictions differ from the library's (see above)")
  endif()
endif()
if(SIZE)
  execute_process(COMMAND ${SIZE} -A ${ELF})
  execute_process(COMMAND ${SIZE} ${ELF})
endif()
