// SPDX-License-Identifier: MIT
#pragma once
// A small binary format shared by every save/load in pggpm (GP models, networks,
// optimiser moments, replay buffers, random generators, whole checkpoints).
//
// The record's framing and its non-throwing parser are io/record.hpp's (magic, tag,
// version, payload length, payload, FNV-1a 64 checksum; little-endian numbers; matrices
// as rows, cols, scalar width and column-major data, so a loader can refuse a mismatched
// dimension or scalar type by name). Records nest: a checkpoint is a record whose
// payload holds the records of its parts.
//
// BinaryReader is that parser with messages: it reports the first problem with
// PGGPM_ENSURE (what, expected, found); save/load round-trips bit for bit.

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "pggpm/core/assert.hpp"
#include "pggpm/io/record.hpp"

namespace pggpm::io {

/// Builds one record in memory. `tag` is four characters naming the record type;
/// `finish()` returns the complete record.
class BinaryWriter {
 public:
  BinaryWriter(const char* tag, std::uint32_t version) {
    buffer_.append(kMagic, sizeof(kMagic));
    buffer_.append(tag, 4);
    pod(version);
    pod(std::uint64_t{0});  // payload length, patched by finish()
  }

  template <class T>
  void pod(const T& value) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "pod() takes numbers");
    char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    buffer_.append(raw, sizeof(T));
  }

  void boolean(bool value) { pod(static_cast<std::uint8_t>(value ? 1 : 0)); }

  void string(std::string_view s) {
    pod(static_cast<std::uint64_t>(s.size()));
    buffer_.append(s.data(), s.size());
  }

  /// A nested record (from another writer's finish()).
  void record(const std::string& r) { string(r); }

  template <class Derived>
  void matrix(const Eigen::DenseBase<Derived>& m) {
    using Scalar = typename Derived::Scalar;
    static_assert(std::is_arithmetic_v<Scalar>, "matrix() takes real matrices");
    pod(static_cast<std::int64_t>(m.rows()));
    pod(static_cast<std::int64_t>(m.cols()));
    pod(static_cast<std::uint8_t>(sizeof(Scalar)));
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      for (Eigen::Index i = 0; i < m.rows(); ++i) pod(static_cast<Scalar>(m(i, j)));
  }

  std::string finish() {
    const std::uint64_t payload = buffer_.size() - kHeaderSize;
    std::memcpy(&buffer_[kHeaderSize - 8], &payload, 8);
    const std::uint64_t sum = fnv1a64(buffer_.data(), buffer_.size());
    std::string out = buffer_;
    char raw[8];
    std::memcpy(raw, &sum, 8);
    out.append(raw, 8);
    return out;
  }

 private:
  std::string buffer_;
};

/// Reads one record, checking magic, tag, version, length and checksum up front.
/// `what` names the thing being loaded in every error message ("GP model", ...).
class BinaryReader {
 public:
  BinaryReader(std::string_view record, const char* tag, std::uint32_t version, const char* what) : what_(what) {
    const RecordStatus s = parser_.open(record.data(), record.size(), tag, version);
    PGGPM_ENSURE(s != RecordStatus::kTruncated, "%s: truncated (%zu bytes, a record has at least %zu)", what_,
                 record.size(), kHeaderSize + kChecksumSize);
    PGGPM_ENSURE(s != RecordStatus::kNotARecord, "%s: not a pggpm file (wrong magic)", what_);
    PGGPM_ENSURE(s != RecordStatus::kWrongType, "%s: wrong record type '%.4s' (expected '%.4s')", what_,
                 parser_.found_tag(), tag);
    PGGPM_ENSURE(s != RecordStatus::kUnsupportedVersion, "%s: unsupported version %u (this build reads version %u)",
                 what_, static_cast<unsigned>(parser_.found_version()), static_cast<unsigned>(version));
    PGGPM_ENSURE(s != RecordStatus::kSizeMismatch,
                 "%s: size mismatch (header says %llu payload bytes, file has %zu): truncated or padded", what_,
                 static_cast<unsigned long long>(parser_.stated_payload()), parser_.payload_size());
    PGGPM_ENSURE(s == RecordStatus::kOk, "%s: checksum mismatch (corrupt file)", what_);
  }

  const char* what() const { return what_; }

  template <class T>
  T pod() {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "pod() reads numbers");
    T value{};
    if (!parser_.pod(value)) truncated(sizeof(T));
    return value;
  }

  bool boolean() {
    const auto b = pod<std::uint8_t>();
    PGGPM_ENSURE(b <= 1, "%s: corrupt boolean field", what_);
    return b == 1;
  }

  std::string_view string() {
    const auto n = pod<std::uint64_t>();
    const char* p = nullptr;
    if (!parser_.bytes(n, &p)) truncated(n);
    return std::string_view(p, static_cast<std::size_t>(n));
  }

  std::string_view record() { return string(); }

  /// Reads a matrix into `m`. `rows`/`cols` of -1 accept any size (within what the
  /// matrix type allows); otherwise the stored size must match.
  template <class Derived>
  void matrix(Eigen::PlainObjectBase<Derived>& m, Eigen::Index rows = -1, Eigen::Index cols = -1) {
    using Scalar = typename Derived::Scalar;
    const MatrixField f = matrix_field<Scalar>(rows, cols);
    PGGPM_ENSURE((Derived::RowsAtCompileTime == Eigen::Dynamic || Derived::RowsAtCompileTime == f.rows) &&
                     (Derived::ColsAtCompileTime == Eigen::Dynamic || Derived::ColsAtCompileTime == f.cols),
                 "%s: stored matrix is %lldx%lld, which this type cannot hold", what_, static_cast<long long>(f.rows),
                 static_cast<long long>(f.cols));
    m.resize(f.rows, f.cols);
    const std::size_t bytes = static_cast<std::size_t>(f.rows * f.cols) * sizeof(Scalar);
    if (bytes > 0) std::memcpy(m.data(), f.data, bytes);  // an empty matrix may hold no buffer
  }

  /// Reads a matrix into an existing block (no resizing; the size must match).
  template <class Derived>
  void matrix_into(Eigen::DenseBase<Derived>& block) {
    using Scalar = typename Derived::Scalar;
    const MatrixField f = matrix_field<Scalar>(block.rows(), block.cols());
    for (Eigen::Index j = 0; j < f.cols; ++j)
      for (Eigen::Index i = 0; i < f.rows; ++i)
        std::memcpy(&block(i, j), f.data + static_cast<std::size_t>(j * f.rows + i) * sizeof(Scalar), sizeof(Scalar));
  }

  /// Every byte of the payload must have been consumed.
  void expect_end() const {
    PGGPM_ENSURE(parser_.remaining() == 0, "%s: %zu unexpected trailing bytes", what_, parser_.remaining());
  }

 private:
  // Reads a matrix field, reporting a wrong scalar width, size or missing data by name.
  template <class Scalar>
  MatrixField matrix_field(Eigen::Index rows, Eigen::Index cols) {
    const std::size_t at = parser_.position(), left = parser_.remaining();
    MatrixField f;
    const RecordStatus s = parser_.matrix(sizeof(Scalar), rows, cols, f);
    PGGPM_ENSURE(s != RecordStatus::kWrongScalar, "%s: stored scalar is %u bytes wide, this build expects %zu", what_,
                 static_cast<unsigned>(f.width), sizeof(Scalar));
    PGGPM_ENSURE(s != RecordStatus::kBadMatrixSize || (f.rows >= 0 && f.cols >= 0), "%s: negative matrix size", what_);
    PGGPM_ENSURE(s != RecordStatus::kBadMatrixSize, "%s: stored matrix is %lldx%lld, expected %lldx%lld", what_,
                 static_cast<long long>(f.rows), static_cast<long long>(f.cols), static_cast<long long>(rows),
                 static_cast<long long>(cols));
    PGGPM_ENSURE(s == RecordStatus::kOk, "%s: truncated (the matrix at offset %zu does not fit in the %zu bytes left)",
                 what_, at, left);
    return f;
  }

  [[noreturn]] void truncated(std::uint64_t n) const {
    ::pggpm::detail::raise(__FILE__, __LINE__, "%s: truncated (needs %llu more bytes at offset %zu, %zu left)", what_,
                           static_cast<unsigned long long>(n), parser_.position(), parser_.remaining());
  }

  RecordParser parser_;
  const char* what_;
};

}  // namespace pggpm::io
