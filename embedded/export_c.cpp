// SPDX-License-Identifier: MIT
// pggpm_export_c <policy.pggpm> <name> <out.h>: writes a FrozenPolicy record as one
// self-contained C99 header (nn/export_c.hpp), atomically. Refuses a record larger than
// kMaxRecordBytes and a name longer than nn::kMaxExportNameLength, with a message.
#include <cstddef>
#include <cstdio>
#include <exception>
#include <string>

#include "pggpm/io/file.hpp"
#include "pggpm/nn/export_c.hpp"
#include "pggpm/nn/freeze.hpp"

// The largest policy record read, 64 MiB (16 million floats: a thousand times the
// 128-128 actors of rl/presets.hpp, and far beyond the flash of the targets the header
// is for). Reading stops one byte past it, so /dev/zero or a FIFO is refused with a
// message instead of exhausting memory.
constexpr std::size_t kMaxRecordBytes = std::size_t{64} << 20;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr,
                 "usage: pggpm_export_c <policy.pggpm> <name> <out.h>\n"
                 "  writes the policy as one C99 header: <name>_parameters, <name>_act\n");
    return 2;
  }
  try {
    const std::string record = pggpm::io::read_file(argv[1], kMaxRecordBytes);
    const pggpm::nn::FrozenPolicy policy = pggpm::nn::load_policy(record);
    std::string source = argv[1];
    source = source.substr(source.find_last_of('/') + 1);  // the file name only: same header from any checkout
    pggpm::io::write_file_atomic(argv[3], pggpm::nn::export_c_header(policy, argv[2], source));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pggpm_export_c: %s: %s\n", argv[1], e.what());
    return 1;
  }
  return 0;
}
