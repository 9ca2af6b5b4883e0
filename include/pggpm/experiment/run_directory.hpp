// SPDX-License-Identifier: MIT
#pragma once
// An output directory that belongs to one process at a time, and the pieces the apps
// write into it without ever leaving a half-written result:
//   RunDirectory   mkdir -p, then an exclusive flock(2) on the directory itself for the
//                  lifetime of the object: a second process (or a second RunDirectory on
//                  the same path) is refused with a message naming the directory;
//   LineAppender   an existing file opened O_APPEND|O_NOFOLLOW; append() writes whole
//                  lines with one write(2) and fdatasync(2)s them, so a crash keeps every
//                  line written before it and at worst loses the last;
//   OutputLayout   which entries of a directory are an app's own outputs (plus the
//                  temporary files of io::write_file_atomic), so "--overwrite" removes
//                  those and refuses to touch anything else.
// Errors are std::invalid_argument (a bad or busy directory: the user's to fix) or
// std::runtime_error (the file system failed).

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "pggpm/io/file.hpp"

namespace pggpm::experiment {

inline bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

inline bool path_exists(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

/// mkdir -p.
inline void make_directories(const std::string& path) {
  std::string partial;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!partial.empty() && !is_directory(partial) && ::mkdir(partial.c_str(), 0777) != 0 && !is_directory(partial))
        throw std::runtime_error("cannot create directory '" + partial + "': " + std::strerror(errno));
    }
    if (i < path.size()) partial += path[i];
  }
}

/// The names in a directory (without "." and ".."), sorted.
inline std::vector<std::string> directory_entries(const std::string& path) {
  DIR* d = ::opendir(path.c_str());
  if (!d) throw std::runtime_error("cannot list directory '" + path + "': " + std::strerror(errno));
  std::vector<std::string> out;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name != "." && name != "..") out.push_back(name);
  }
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

class RunDirectory {
 public:
  explicit RunDirectory(std::string path) : path_(std::move(path)) {
    if (path_.empty()) throw std::invalid_argument("the output directory is empty (give --out a directory name)");
    while (path_.size() > 1 && path_.back() == '/') path_.pop_back();
    make_directories(path_);
    fd_ = ::open(path_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error("cannot open output directory '" + path_ + "': " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd_);
      if (err == EWOULDBLOCK)
        throw std::invalid_argument("output directory '" + path_ + "' is in use by another process");
      throw std::runtime_error("cannot lock output directory '" + path_ + "': " + std::strerror(err));
    }
  }
  ~RunDirectory() { ::close(fd_); }  // releases the lock
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  std::vector<std::string> entries() const { return directory_entries(path_); }

 private:
  std::string path_;
  int fd_ = -1;
};

class LineAppender {
 public:
  /// Opens an existing regular file (create it first, e.g. with its header, through
  /// io::write_file_atomic); a symbolic link is refused.
  explicit LineAppender(std::string path) : path_(std::move(path)) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error("cannot open '" + path_ + "' for appending: " + std::strerror(errno));
  }
  ~LineAppender() { ::close(fd_); }
  LineAppender(const LineAppender&) = delete;
  LineAppender& operator=(const LineAppender&) = delete;

  /// Appends complete lines (`lines` ends with '\n') and makes them durable.
  void append(std::string_view lines) {
    if (!lines.empty() && lines.back() != '\n') throw std::logic_error("LineAppender::append: not whole lines");
    if (!io::detail::write_all(fd_, lines) || ::fdatasync(fd_) != 0)
      throw std::runtime_error("cannot append to '" + path_ + "': " + std::strerror(errno));
  }

 private:
  std::string path_;
  int fd_ = -1;
};

/// The outputs an app writes into its directory: top-level files and folders of files
/// with given suffixes. Temporary files of io::write_file_atomic ("<name>.tmp.<...>") of
/// any of them count as outputs too.
struct OutputLayout {
  std::vector<std::string> files;
  struct Folder {
    std::string name;
    std::vector<std::string> suffixes;
  };
  std::vector<Folder> folders;

  static bool is_temporary_of(const std::string& entry, const std::string& name) {
    return entry.rfind(name + ".tmp.", 0) == 0;
  }
  static bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
  }

  bool is_output_file(const std::string& entry) const {
    for (const std::string& f : files)
      if (entry == f || is_temporary_of(entry, f)) return true;
    return false;
  }
  static bool is_output_in(const Folder& folder, const std::string& entry) {
    for (const std::string& s : folder.suffixes)
      if (ends_with(entry, s) || entry.find(s + ".tmp.") != std::string::npos) return true;
    return false;
  }

  /// Entries of `dir` that are not outputs (relative paths); empty: only outputs.
  std::vector<std::string> foreign_entries(const RunDirectory& dir) const {
    std::vector<std::string> foreign;
    for (const std::string& e : dir.entries()) {
      const Folder* folder = nullptr;
      for (const Folder& f : folders)
        if (f.name == e) folder = &f;
      struct stat st {};
      const bool real_directory = ::lstat(dir.file(e).c_str(), &st) == 0 && S_ISDIR(st.st_mode);
      if (folder && real_directory) {
        for (const std::string& inner : directory_entries(dir.file(e)))
          if (!is_output_in(*folder, inner)) foreign.push_back(e + "/" + inner);
      } else if (folder || !is_output_file(e) || real_directory) {
        foreign.push_back(e);
      }
    }
    return foreign;
  }

  /// True if `dir` holds something and all of it is temporary files of top-level outputs:
  /// what a process killed during its first write leaves ("config.json.tmp.<pid>.<n>"
  /// before config.json is renamed into place). Such a directory holds no run yet.
  bool holds_only_temporaries(const RunDirectory& dir) const {
    const std::vector<std::string> entries = dir.entries();
    for (const std::string& e : entries)
      if (!is_output_file(e) || e.find(".tmp.") == std::string::npos || is_directory(dir.file(e))) return false;
    return !entries.empty();
  }

  /// Removes the temporary files a killed writer left behind ("<name>.tmp.<pid>.<n>" of
  /// io::write_file_atomic, at the top level and in the folders): they are unfinished by
  /// definition, and the directory lock guarantees that no live process is writing them.
  void remove_temporaries(const RunDirectory& dir) const {
    const auto temporary = [](const std::string& entry) { return entry.find(".tmp.") != std::string::npos; };
    for (const std::string& e : dir.entries()) {
      if (is_output_file(e) && temporary(e)) unlink_or_throw(dir.file(e));
    }
    for (const Folder& f : folders) {
      const std::string p = dir.file(f.name);
      if (!is_directory(p)) continue;
      for (const std::string& inner : directory_entries(p))
        if (is_output_in(f, inner) && temporary(inner)) unlink_or_throw(p + "/" + inner);
    }
    io::sync_directory(dir.path());
  }

  /// Removes every output in `dir` (symbolic links are removed, never followed); throws
  /// std::invalid_argument, before removing anything, if the directory holds anything else.
  void remove_outputs(const RunDirectory& dir) const {
    const std::vector<std::string> foreign = foreign_entries(dir);
    if (!foreign.empty())
      throw std::invalid_argument("output directory '" + dir.path() + "' holds '" + foreign.front() +
                                  "', which is not an output of this program: refusing to overwrite it");
    for (const std::string& e : dir.entries()) {
      const std::string p = dir.file(e);
      if (is_directory(p) && !is_output_file(e)) {
        for (const std::string& inner : directory_entries(p)) unlink_or_throw(p + "/" + inner);
        if (::rmdir(p.c_str()) != 0) throw std::runtime_error("cannot remove '" + p + "': " + std::strerror(errno));
      } else {
        unlink_or_throw(p);
      }
    }
    io::sync_directory(dir.path());
  }

 private:
  static void unlink_or_throw(const std::string& p) {
    if (::unlink(p.c_str()) != 0) throw std::runtime_error("cannot remove '" + p + "': " + std::strerror(errno));
  }
};

}  // namespace pggpm::experiment
