# SPDX-License-Identifier: MIT
# expect_failure(rc stderr code fragment why): the command exited with `code` and said
# `fragment` on stderr (include()d by the apps' ctest drivers).
function(expect_failure rc stderr code fragment why)
  if(NOT rc STREQUAL "${code}")
    message(FATAL_ERROR "${why}: exit ${rc}, expected ${code}:\n${stderr}")
  endif()
  string(FIND "${stderr}" "${fragment}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${why}: stderr does not say '${fragment}':\n${stderr}")
  endif()
endfunction()
