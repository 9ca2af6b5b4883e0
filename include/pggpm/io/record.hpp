// SPDX-License-Identifier: MIT
#pragma once
// The framing of pggpm's binary records, parsed without exceptions, allocation or Eigen:
// the one parser behind io::BinaryReader (io/binary.hpp throws on top of it) and the
// target-side policy loader (nn/frozen_policy.hpp), so a microcontroller can read a
// record with nothing but this header.
//
// A record is
//   magic "PGGPM\x1a\n\0" (8 bytes) | tag (4 chars) | version (u32) | payload length (u64)
//   | payload | FNV-1a 64 checksum of everything before it (u64)
// All numbers are little-endian, fixed width, read and written with memcpy: the host
// must be little-endian (checked at compile time where the compiler says). A matrix
// field is rows (i64), cols (i64), scalar width (u8) and the column-major data.
//
//   io::RecordParser p;
//   if (p.open(data, size, "POLI", 1) != io::RecordStatus::kOk) ...;   // framing, checksum
//   std::uint32_t n;  if (!p.pod(n)) ...;                               // fields, in order
//   io::MatrixField w; if (p.matrix(sizeof(float), rows, cols, w) != kOk) ...;
//   if (p.remaining() != 0) ...;                                        // trailing bytes
// Every read is bounds-checked and reports failure as a value; nothing is copied (a
// matrix field is a pointer to its bytes, possibly unaligned: read them with memcpy).

#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "pggpm's binary format assumes a little-endian host");
#endif

namespace pggpm::io {

inline constexpr char kMagic[8] = {'P', 'G', 'G', 'P', 'M', '\x1a', '\n', '\0'};
inline constexpr std::size_t kHeaderSize = 8 + 4 + 4 + 8;
inline constexpr std::size_t kChecksumSize = 8;

inline std::uint64_t fnv1a64(const char* data, std::size_t n) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

/// The outcome of opening a record or reading a field.
enum class RecordStatus : std::uint8_t {
  kOk = 0,
  kTruncated,           ///< shorter than a header and checksum, or than a field needs
  kNotARecord,          ///< wrong magic
  kWrongType,           ///< another record type (tag)
  kUnsupportedVersion,  ///< this type, another version
  kSizeMismatch,        ///< the header's payload length differs from the record's size
  kChecksumMismatch,    ///< corrupt
  kWrongScalar,         ///< a matrix stored with another scalar width
  kBadMatrixSize,       ///< a negative matrix size, or not the size asked for
};

/// A matrix field as stored: its size, scalar width and (unaligned) column-major data.
struct MatrixField {
  std::int64_t rows = 0, cols = 0;
  std::uint8_t width = 0;
  const char* data = nullptr;
};

/// A bounds-checked cursor over one record's payload.
class RecordParser {
 public:
  /// Checks magic, tag, version, payload length and checksum, in that order; on kOk the
  /// cursor stands at the payload's first byte. What the header said stays readable
  /// (found_tag, found_version, stated_payload) for a message.
  RecordStatus open(const char* data, std::size_t size, const char* tag, std::uint32_t version) noexcept {
    data_ = data;
    size_ = size;
    pos_ = end_ = 0;
    if (size < kHeaderSize + kChecksumSize) return RecordStatus::kTruncated;
    if (std::memcmp(data, kMagic, sizeof(kMagic)) != 0) return RecordStatus::kNotARecord;
    std::memcpy(found_tag_, data + 8, 4);
    if (std::memcmp(found_tag_, tag, 4) != 0) return RecordStatus::kWrongType;
    std::memcpy(&found_version_, data + 12, 4);
    if (found_version_ != version) return RecordStatus::kUnsupportedVersion;
    std::memcpy(&stated_payload_, data + 16, 8);
    if (stated_payload_ != size - kHeaderSize - kChecksumSize) return RecordStatus::kSizeMismatch;
    std::uint64_t stored;
    std::memcpy(&stored, data + size - kChecksumSize, 8);
    if (stored != fnv1a64(data, size - kChecksumSize)) return RecordStatus::kChecksumMismatch;
    pos_ = kHeaderSize;
    end_ = size - kChecksumSize;
    return RecordStatus::kOk;
  }

  /// The header's four tag characters (not terminated), version and payload length.
  const char* found_tag() const noexcept { return found_tag_; }
  std::uint32_t found_version() const noexcept { return found_version_; }
  std::uint64_t stated_payload() const noexcept { return stated_payload_; }
  /// The record's size, and the payload bytes actually present.
  std::size_t size() const noexcept { return size_; }
  std::size_t payload_size() const noexcept {
    return size_ >= kHeaderSize + kChecksumSize ? size_ - kHeaderSize - kChecksumSize : 0;
  }

  /// Offset of the next field from the record's start, and payload bytes left after it.
  std::size_t position() const noexcept { return pos_; }
  std::size_t remaining() const noexcept { return end_ - pos_; }

  /// Reads one number; false (nothing consumed) if fewer than sizeof(T) bytes remain.
  template <class T>
  bool pod(T& value) noexcept {
    if (remaining() < sizeof(T)) return false;
    std::memcpy(&value, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }

  /// n raw bytes (a string, a nested record): *out points at them. false if fewer remain.
  bool bytes(std::uint64_t n, const char** out) noexcept {
    if (n > remaining()) return false;
    *out = data_ + pos_;
    pos_ += static_cast<std::size_t>(n);
    return true;
  }

  /// A matrix field of `scalar_size`-byte scalars and, unless -1, exactly rows × cols.
  /// Checks, in order: its header is present (kTruncated), the scalar width
  /// (kWrongScalar), the size (kBadMatrixSize), that its data is present (kTruncated).
  RecordStatus matrix(std::size_t scalar_size, std::int64_t rows, std::int64_t cols, MatrixField& out) noexcept {
    out = MatrixField{};
    if (!pod(out.rows) || !pod(out.cols) || !pod(out.width)) return RecordStatus::kTruncated;
    if (out.width != scalar_size) return RecordStatus::kWrongScalar;
    if (out.rows < 0 || out.cols < 0) return RecordStatus::kBadMatrixSize;
    if ((rows >= 0 && out.rows != rows) || (cols >= 0 && out.cols != cols)) return RecordStatus::kBadMatrixSize;
    const std::uint64_t room = remaining() / scalar_size;  // elements left, without overflow
    const auto r = static_cast<std::uint64_t>(out.rows), c = static_cast<std::uint64_t>(out.cols);
    if (c != 0 && r > room / c) return RecordStatus::kTruncated;
    out.data = data_ + pos_;
    pos_ += static_cast<std::size_t>(r * c * scalar_size);
    return RecordStatus::kOk;
  }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0, pos_ = 0, end_ = 0;
  char found_tag_[4] = {};
  std::uint32_t found_version_ = 0;
  std::uint64_t stated_payload_ = 0;
};

}  // namespace pggpm::io
