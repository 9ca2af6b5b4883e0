// SPDX-License-Identifier: MIT
#pragma once
// Shared by the libFuzzer targets in this folder (built and run by tools/fuzz.sh).
// Each target defines
//   std::string seed();                  a valid input (a real record, a real config)
//   void consume(std::string_view data);  the loader under test
// A loader may refuse its input only with pggpm::Error (records) or
// std::invalid_argument (the JSON config); anything else — another exception, a crash,
// a leak, undefined behaviour (ASan + UBSan) — is a finding.
// With PGGPM_FUZZ_SEED_DIR set, the target first writes seed() there as "seed", so the
// corpus starts from a valid input.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "pggpm/core/assert.hpp"

std::string seed();
void consume(std::string_view data);

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("PGGPM_FUZZ_SEED_DIR")) {
    const std::string s = seed();
    const std::string path = std::string(dir) + "/seed";
    if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
      std::fwrite(s.data(), 1, s.size(), f);
      std::fclose(f);
    }
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  consume(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
