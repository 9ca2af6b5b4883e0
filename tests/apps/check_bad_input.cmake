# SPDX-License-Identifier: MIT
# One case of bad_inputs.txt (cmake -P):
#   -DEXE=<app> -DOUT=<dir> -DCODE=<exit code> -DEXPECT=<fragment> -DARGS=<a;b;...>
# The app must exit with CODE, say EXPECT on stderr and leave no results in OUT
# (--out OUT is put first unless ARGS sets --out or names @OUT@, which becomes OUT).
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${OUT}")
set(args ${ARGS})
if(ARGS MATCHES "@OUT@")  # a tool without --out (pggpm_export_c): @OUT@ is the folder
  string(REPLACE "@OUT@" "${OUT}" args "${ARGS}")
  file(MAKE_DIRECTORY "${OUT}")
elseif(NOT ARGS MATCHES "--out")
  list(PREPEND args --out "${OUT}")
endif()
include("${CMAKE_CURRENT_LIST_DIR}/expect_failure.cmake")
execute_process(COMMAND "${EXE}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
expect_failure("${rc}" "${stderr}" "${CODE}" "${EXPECT}" "${EXE}")
# A bad value is echoed once at most.
foreach(a ${ARGS})
  string(LENGTH "${a}" n)
  if(n GREATER 12 AND NOT a MATCHES "^--|/")
    string(REGEX MATCHALL "${a}" hits "${stderr}")
    list(LENGTH hits k)
    if(k GREATER 1)
      message(FATAL_ERROR "'${a}' is echoed ${k} times:\n${stderr}")
    endif()
  endif()
endforeach()
foreach(f episodes.csv config.json summary.json policies runs model_fit.csv policy.h)
  if(EXISTS "${OUT}/${f}")
    message(FATAL_ERROR "the failed run left ${OUT}/${f}")
  endif()
endforeach()
