// SPDX-License-Identifier: MIT
// Must NOT link: the image forbids the heap (embedded/cortex_m4/CMakeLists.txt wraps
// malloc and its relatives to undefined symbols, and provides no _sbrk). ctest builds
// this target and expects the link error.
#include <cstdlib>

namespace firmware {
int run();
}

int firmware::run() {
  void* p = std::malloc(16);
  return p == nullptr;
}
