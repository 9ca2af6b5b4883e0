#pragma once
// A small binary format shared by every save/load in pggpm (GP models, networks,
// optimiser moments, replay buffers, random generators, whole checkpoints).
//
// A record is
//   magic "PGGPM\x1a\n\0" (8 bytes) | tag (4 chars) | version (u32) | payload length (u64)
//   | payload | FNV-1a 64 checksum of everything before it (u64)
// All numbers are little-endian, fixed width, written with memcpy: the host must be
// little-endian (checked at compile time where the compiler says). Matrices are stored
// as rows (i64), cols (i64), scalar width (u8) and column-major data, so a loader can
// refuse a mismatched dimension or scalar type by name. Records nest: a checkpoint is
// a record whose payload holds the records of its parts.
//
// Loading validates everything before it is used and reports the first problem with
// PGGPM_ENSURE (what, expected, found); save/load round-trips bit for bit.

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "pggpm/core/assert.hpp"

#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "pggpm's binary format assumes a little-endian host");
#endif

namespace pggpm::io {

inline constexpr char kMagic[8] = {'P', 'G', 'G', 'P', 'M', '\x1a', '\n', '\0'};
inline constexpr std::size_t kHeaderSize = 8 + 4 + 4 + 8;

inline std::uint64_t fnv1a64(const char* data, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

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
  BinaryReader(std::string_view record, const char* tag, std::uint32_t version, const char* what)
      : data_(record), what_(what) {
    PGGPM_ENSURE(data_.size() >= kHeaderSize + 8, "%s: truncated (%zu bytes, a record has at least %zu)",
                 what_, data_.size(), kHeaderSize + 8);
    PGGPM_ENSURE(std::memcmp(data_.data(), kMagic, sizeof(kMagic)) == 0,
                 "%s: not a pggpm file (wrong magic)", what_);
    PGGPM_ENSURE(std::memcmp(data_.data() + 8, tag, 4) == 0,
                 "%s: wrong record type '%.4s' (expected '%.4s')", what_, data_.data() + 8, tag);
    pos_ = 12;
    const auto v = pod<std::uint32_t>();
    PGGPM_ENSURE(v == version, "%s: unsupported version %u (this build reads version %u)", what_,
                 static_cast<unsigned>(v), static_cast<unsigned>(version));
    const auto payload = pod<std::uint64_t>();
    PGGPM_ENSURE(payload == data_.size() - kHeaderSize - 8,
                 "%s: size mismatch (header says %llu payload bytes, file has %zu): truncated or padded", what_,
                 static_cast<unsigned long long>(payload), data_.size() - kHeaderSize - 8);
    std::uint64_t stored;
    std::memcpy(&stored, data_.data() + data_.size() - 8, 8);
    PGGPM_ENSURE(stored == fnv1a64(data_.data(), data_.size() - 8), "%s: checksum mismatch (corrupt file)", what_);
    end_ = data_.size() - 8;
  }

  const char* what() const { return what_; }

  template <class T>
  T pod() {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "pod() reads numbers");
    need(sizeof(T));
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  bool boolean() {
    const auto b = pod<std::uint8_t>();
    PGGPM_ENSURE(b <= 1, "%s: corrupt boolean field", what_);
    return b == 1;
  }

  std::string_view string() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string_view s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }

  std::string_view record() { return string(); }

  /// Reads a matrix into `m`. `rows`/`cols` of -1 accept any size (within what the
  /// matrix type allows); otherwise the stored size must match.
  template <class Derived>
  void matrix(Eigen::PlainObjectBase<Derived>& m, Eigen::Index rows = -1, Eigen::Index cols = -1) {
    using Scalar = typename Derived::Scalar;
    const auto [r, c] = matrix_header<Scalar>(rows, cols);
    PGGPM_ENSURE((Derived::RowsAtCompileTime == Eigen::Dynamic || Derived::RowsAtCompileTime == r) &&
                     (Derived::ColsAtCompileTime == Eigen::Dynamic || Derived::ColsAtCompileTime == c),
                 "%s: stored matrix is %lldx%lld, which this type cannot hold", what_, static_cast<long long>(r),
                 static_cast<long long>(c));
    m.resize(r, c);
    const std::size_t bytes = static_cast<std::size_t>(r * c) * sizeof(Scalar);
    if (bytes > 0) std::memcpy(m.data(), data_.data() + pos_, bytes);  // an empty matrix may hold no buffer
    pos_ += bytes;
  }

  /// Reads a matrix into an existing block (no resizing; the size must match).
  template <class Derived>
  void matrix_into(Eigen::DenseBase<Derived>& block) {
    using Scalar = typename Derived::Scalar;
    const auto [r, c] = matrix_header<Scalar>(block.rows(), block.cols());
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) block(i, j) = pod<Scalar>();
  }

  /// Every byte of the payload must have been consumed.
  void expect_end() const {
    PGGPM_ENSURE(pos_ == end_, "%s: %zu unexpected trailing bytes", what_, end_ - pos_);
  }

 private:
  // Reads and checks a matrix header (size, scalar width) and that its data is present.
  template <class Scalar>
  std::pair<std::int64_t, std::int64_t> matrix_header(Eigen::Index rows, Eigen::Index cols) {
    const auto r = pod<std::int64_t>();
    const auto c = pod<std::int64_t>();
    const auto width = pod<std::uint8_t>();
    PGGPM_ENSURE(width == sizeof(Scalar), "%s: stored scalar is %u bytes wide, this build expects %zu", what_,
                 static_cast<unsigned>(width), sizeof(Scalar));
    PGGPM_ENSURE(r >= 0 && c >= 0, "%s: negative matrix size", what_);
    PGGPM_ENSURE((rows < 0 || r == rows) && (cols < 0 || c == cols),
                 "%s: stored matrix is %lldx%lld, expected %lldx%lld", what_, static_cast<long long>(r),
                 static_cast<long long>(c), static_cast<long long>(rows), static_cast<long long>(cols));
    const std::uint64_t room = (end_ - pos_) / sizeof(Scalar);  // elements left, without overflow
    PGGPM_ENSURE(c == 0 || static_cast<std::uint64_t>(r) <= room / static_cast<std::uint64_t>(c),
                 "%s: truncated (a %lldx%lld matrix does not fit in the %zu bytes left)", what_,
                 static_cast<long long>(r), static_cast<long long>(c), end_ - pos_);
    return {r, c};
  }

  void need(std::uint64_t n) const {
    PGGPM_ENSURE(n <= end_ - pos_, "%s: truncated (needs %llu more bytes at offset %zu, %zu left)", what_,
                 static_cast<unsigned long long>(n), pos_, end_ - pos_);
  }

  std::string_view data_;
  const char* what_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
};

}  // namespace pggpm::io
