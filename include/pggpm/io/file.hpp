#pragma once
// Whole-file reads and crash-safe writes. `write_file_atomic` writes to a temporary
// file beside the target and renames it over the target only after everything was
// written and flushed, so an existing file is never left half-written.

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

#include "pggpm/core/assert.hpp"

namespace pggpm::io {

inline std::string read_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  PGGPM_ENSURE(f != nullptr, "cannot open '%s' for reading: %s", path.c_str(), std::strerror(errno));
  std::string out;
  char chunk[1 << 16];
  std::size_t n;
  while ((n = std::fread(chunk, 1, sizeof(chunk), f)) > 0) out.append(chunk, n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  PGGPM_ENSURE(!failed, "error while reading '%s'", path.c_str());
  return out;
}

inline void write_file_atomic(const std::string& path, std::string_view data) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  PGGPM_ENSURE(f != nullptr, "cannot open '%s' for writing: %s", tmp.c_str(), std::strerror(errno));
  const bool wrote = std::fwrite(data.data(), 1, data.size(), f) == data.size();
  const bool flushed = std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!(wrote && flushed && closed)) {
    std::remove(tmp.c_str());
    PGGPM_ENSURE(false, "cannot write '%s' (disk full?)", path.c_str());
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    PGGPM_ENSURE(false, "cannot move '%s' into place: %s", path.c_str(), std::strerror(err));
  }
}

}  // namespace pggpm::io
