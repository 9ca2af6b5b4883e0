# SPDX-License-Identifier: MIT
# pggpm_add_header_check(<target> <include-dir> <link-targets...>)
#
# An object library that compiles every public header under <include-dir>/pggpm on its own:
# one generated translation unit per header that includes it and nothing else (twice, so a
# header without #pragma once fails as well). A header that is not self-contained, or that
# warns under our flags, breaks the build. New headers are picked up at the next build
# (CONFIGURE_DEPENDS).
function(pggpm_add_header_check target include_dir)
  file(GLOB_RECURSE _headers CONFIGURE_DEPENDS RELATIVE ${include_dir} ${include_dir}/pggpm/*.hpp)
  list(SORT _headers)
  set(_sources)
  foreach(_header IN LISTS _headers)
    string(REGEX REPLACE "\\.hpp$" ".cpp" _source ${CMAKE_CURRENT_BINARY_DIR}/${target}/${_header})
    set(_content "#include <${_header}>\n#include <${_header}>\n")
    # Rewritten only when it changes, so a reconfigure recompiles nothing.
    set(_old "")
    if(EXISTS ${_source})
      file(READ ${_source} _old)
    endif()
    if(NOT _old STREQUAL _content)
      file(WRITE ${_source} "${_content}")
    endif()
    list(APPEND _sources ${_source})
  endforeach()
  # Drop the units of headers that are gone.
  file(GLOB_RECURSE _generated ${CMAKE_CURRENT_BINARY_DIR}/${target}/*.cpp)
  foreach(_stale IN LISTS _generated)
    if(NOT _stale IN_LIST _sources)
      file(REMOVE ${_stale})
    endif()
  endforeach()
  add_library(${target} OBJECT ${_sources})
  target_link_libraries(${target} PRIVATE ${ARGN})
endfunction()
