# SPDX-License-Identifier: MIT
# Runs fit_pendulum_model with a tiny budget and checks what it leaves in OUT:
#   cmake -DEXE=<fit_pendulum_model> -DOUT=<dir> -P check_fit_pendulum_model.cmake
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${EXE} --runs 1 --samples 200 --test-samples 50 --every 100 --out ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fit_pendulum_model exited with ${rc}: ${err}")
endif()
foreach(f model_fit.csv model_fit_summary.json)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "fit_pendulum_model left no ${f}")
  endif()
endforeach()
file(STRINGS ${OUT}/model_fit.csv lines)
list(GET lines 0 header)
if(NOT header MATCHES "^setting,run,samples,mse_cos,mse_sin,mse_thetadot,mse_reward,basis_transition,basis_reward")
  message(FATAL_ERROR "unexpected CSV header: ${header}")
endif()
list(LENGTH lines n)
if(NOT n EQUAL 7)  # header + 3 settings x 2 checkpoints
  message(FATAL_ERROR "expected 6 rows, got ${n} lines")
endif()
foreach(setting paper default best)
  list(FILTER lines EXCLUDE REGEX "^${setting},0,(100|200),[0-9.e+-]+,[0-9.e+-]+,[0-9.e+-]+,[0-9.e+-]+,[0-9]+,[0-9]+,")
endforeach()
if(NOT lines STREQUAL "${header}")
  message(FATAL_ERROR "malformed rows (non-numeric MSE or missing setting): ${lines}")
endif()

execute_process(COMMAND ${EXE} --runs 0 --out ${OUT}/bad RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(rc EQUAL 0 OR NOT "${err}${out}" MATCHES "--runs")
  message(FATAL_ERROR "a bad --runs was accepted or not named (exit ${rc}): ${err}${out}")
endif()
