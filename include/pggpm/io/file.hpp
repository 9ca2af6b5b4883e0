// SPDX-License-Identifier: MIT
#pragma once
// Whole-file reads and crash-safe writes (POSIX).
//
// `write_file_atomic(path, data)` never leaves `path` half-written and never writes
// through a planted link:
//   1. the data go to a new temporary file beside the target with a name no other
//      writer uses (`<file>.tmp.<pid>.<n>`), created with O_CREAT|O_EXCL|O_NOFOLLOW
//      (it fails rather than open an existing file or follow a symbolic link);
//   2. the temporary file is fsync'ed, then renamed over the target (rename replaces a
//      symbolic link at `path` itself, it does not write to the link's target);
//   3. the directory is fsync'ed, so the rename survives a crash.
// On any failure the temporary file is removed and pggpm::Error names the path.
//
// `read_file(path, max_bytes)` refuses files larger than `max_bytes` (reading at most
// max_bytes + 1 bytes, so /dev/zero or a FIFO cannot exhaust memory).

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

#include "pggpm/core/assert.hpp"

namespace pggpm::io {

namespace detail {

/// The directory part of `path` ("." when there is none).
inline std::string parent_directory(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

/// Writes all of `data` to `fd`; false on an error (errno set).
inline bool write_all(int fd, std::string_view data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

inline std::string unique_temporary_name(const std::string& path) {
  static std::atomic<std::uint64_t> counter{0};
  return path + ".tmp." + std::to_string(static_cast<long long>(::getpid())) + "." +
         std::to_string(counter.fetch_add(1));
}

}  // namespace detail

/// fsync of a directory (makes a rename or a new entry in it durable).
inline void sync_directory(const std::string& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  PGGPM_ENSURE(fd >= 0, "cannot open directory '%s': %s", directory.c_str(), std::strerror(errno));
  const bool synced = ::fsync(fd) == 0 || errno == EINVAL;  // some file systems cannot sync a directory
  const int err = errno;
  ::close(fd);
  PGGPM_ENSURE(synced, "cannot sync directory '%s': %s", directory.c_str(), std::strerror(err));
}

inline std::string read_file(const std::string& path,
                             std::size_t max_bytes = std::numeric_limits<std::size_t>::max() - 1) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  PGGPM_ENSURE(fd >= 0, "cannot open '%s' for reading: %s", path.c_str(), std::strerror(errno));
  std::string out;
  char chunk[1 << 16];
  int err = 0;
  for (;;) {
    const std::size_t want = std::min<std::size_t>(sizeof(chunk), max_bytes + 1 - out.size());
    const ssize_t n = ::read(fd, chunk, want);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    if (n == 0) break;
    out.append(chunk, static_cast<std::size_t>(n));
    if (out.size() > max_bytes) break;
  }
  ::close(fd);
  PGGPM_ENSURE(err == 0, "error while reading '%s': %s", path.c_str(), std::strerror(err));
  PGGPM_ENSURE(out.size() <= max_bytes, "'%s' is larger than %zu bytes", path.c_str(), max_bytes);
  return out;
}

inline void write_file_atomic(const std::string& path, std::string_view data) {
  PGGPM_ENSURE(!path.empty(), "write_file_atomic: empty path");
  const std::string tmp = detail::unique_temporary_name(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  PGGPM_ENSURE(fd >= 0, "cannot create '%s' (for '%s'): %s", tmp.c_str(), path.c_str(), std::strerror(errno));
  const bool wrote = detail::write_all(fd, data);
  int err = wrote ? 0 : errno;
  const bool synced = wrote && ::fsync(fd) == 0;
  if (wrote && !synced) err = errno;
  const bool closed = ::close(fd) == 0;
  if (synced && !closed) err = errno;
  if (!(wrote && synced && closed)) {
    ::unlink(tmp.c_str());
    PGGPM_ENSURE(false, "cannot write '%s': %s", path.c_str(), std::strerror(err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    ::unlink(tmp.c_str());
    PGGPM_ENSURE(false, "cannot move '%s' into place: %s", path.c_str(), std::strerror(err));
  }
  sync_directory(detail::parent_directory(path));
}

}  // namespace pggpm::io
