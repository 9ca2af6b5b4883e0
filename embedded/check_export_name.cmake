# SPDX-License-Identifier: MIT
# pggpm_export_c with the longest name it accepts (nn::kMaxExportNameLength, 45
# characters) writes the whole header: with the name replaced back it is byte for byte
# the header exported as REFERENCE_NAME, and it compiles and runs as C99 (-Werror).
#   cmake -DEXPORT=<pggpm_export_c> -DCC=<C compiler> -DPOLICY=<record> -DREFERENCE=<header>
#         -DREFERENCE_NAME=<name> -DOUT=<dir> -P check_export_name.cmake
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")
set(name "n23456789012345678901234567890123456789012345")
string(LENGTH "${name}" n)
if(NOT n EQUAL 45)
  message(FATAL_ERROR "the test name has ${n} characters")
endif()
string(TOUPPER "${name}" upper)
string(TOUPPER "${REFERENCE_NAME}" reference_upper)
execute_process(COMMAND "${EXPORT}" "${POLICY}" "${name}" "${OUT}/policy.h" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pggpm_export_c refused a ${n}-character name (${rc}):\n${err}")
endif()
file(READ "${OUT}/policy.h" header)
file(READ "${REFERENCE}" reference)
string(REPLACE "${name}" "${REFERENCE_NAME}" back "${header}")
string(REPLACE "${upper}" "${reference_upper}" back "${back}")
string(REPLACE "${name}.h" "${REFERENCE_NAME}.h" back "${back}")
if(NOT back STREQUAL reference)
  message(FATAL_ERROR "the header for a ${n}-character name is not the reference header with the name replaced")
endif()
file(WRITE "${OUT}/main.c" "#include \"policy.h\"\nint main(void) {\n  float o[${upper}_OBSERVATION_DIM] = {0}, a[${upper}_ACTION_DIM];\n  ${name}_act(o, a);\n  return a[0] == a[0] ? 0 : 1;\n}\n")
execute_process(COMMAND "${CC}" -std=c99 -Wall -Wextra -Wpedantic -Werror -o "${OUT}/main" "${OUT}/main.c" -lm
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the header for a ${n}-character name does not compile as C99:\n${err}")
endif()
execute_process(COMMAND "${OUT}/main" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the compiled header's action is not a number")
endif()
