# SPDX-License-Identifier: MIT
find_package(CLI11 REQUIRED)

# pggpm_add_app(<name> <sources...>): a thin command-line program over the library.
function(pggpm_add_app name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pggpm::experiment pggpm_build_flags CLI11::CLI11)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/apps/common)
endfunction()

file(GLOB _app_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_app_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
