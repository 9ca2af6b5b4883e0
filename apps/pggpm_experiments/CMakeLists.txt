# Experiments to measure Algorithm 2's defaults (not an end-user tool; see docs/sweeps.md).
pggpm_add_app(pggpm_experiments main.cpp)
find_package(Threads REQUIRED)
target_link_libraries(pggpm_experiments PRIVATE Threads::Threads)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(pggpm_experiments PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
