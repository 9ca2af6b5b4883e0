// A downstream program: includes the umbrella header and uses the library.
#include <pggpm/pggpm.hpp>

#include <cstdio>
#include <cstring>

int main() {
  std::printf("pggpm %s\n", pggpm::version_string());
  return std::strcmp(pggpm::version_string(), PGGPM_VERSION_STRING) == 0 ? 0 : 1;
}
