// SPDX-License-Identifier: MIT
#pragma once
// One list of fields per record type, used by both writing and reading (a field visitor).
//
// A record type lists its payload once, in a function template over the visitor:
//
//   template <class Io, class Self>
//   static void fields(Io& io, Self& self) {          // Self: const T (writing) or T (reading)
//     io.pod(self.count_, self.seen_);                // numbers, stored as themselves
//     io.pod(io::stored_as<std::int64_t>(self.n_));   // held as one type, stored as another
//     io.matrix(self.weights_, rows, cols);           // rows/cols checked on reading (-1: any)
//     io.rng(self.rng_);                              // a Pcg64 (pcg64_fields: four words)
//     io.record(self.part_);                          // a nested record: part_.save() / part_.load()
//                                                     // (pod, block, rng and record take several, in order)
//     io.same<std::int64_t>("T: stored %lld, this one %lld", self.dim_);  // must be this object's
//     PGGPM_FIELD_ENSURE(io, self.count_ >= 0, "%s: corrupt count", io.what());
//   }
//
// FieldWriter writes each field (io::BinaryWriter); FieldReader reads it (io::BinaryReader,
// which names truncation, a wrong size or scalar width) into the object it is given and
// runs the PGGPM_FIELD_ENSURE checks where they stand, after the fields before them are
// read; the writer skips them (they hold for any object the type builds). A field that
// must equal this object's (a dimension, a configuration fingerprint) is read into a local
// initialised from the object and then compared. Loading is all-or-nothing: the reader is
// given a copy (load_record) or fresh parts, and the object takes them only once the
// whole record has been read and checked.
//
// save_record(obj) / load_record(obj, record, what) do the rest for a type with static
// kTag / kVersion and a static `fields(io, self)`; `Io::kReading` tells the two apart
// where a type must (building a fresh part from fields already read). A type whose
// earlier form is still read names it with FieldReader's `old` form (tag and version):
// `io.version()` is then the record's.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/io/record.hpp"

/// A check of the fields read so far: PGGPM_ENSURE when reading, nothing when writing.
#define PGGPM_FIELD_ENSURE(io, cond, ...)                                   \
  do {                                                                      \
    if constexpr (std::decay_t<decltype(io)>::kReading) {                   \
      if (!(cond)) ::pggpm::detail::raise(__FILE__, __LINE__, __VA_ARGS__); \
    }                                                                       \
  } while (false)

namespace pggpm::io {

/// A field held as T and stored as Stored (an Eigen::Index as std::int64_t, an enum as
/// std::uint8_t): stored_as<Stored>(x).
template <class Stored, class T>
struct StoredAs {
  T& value;
};
template <class Stored, class T>
StoredAs<Stored, T> stored_as(T& value) {
  return {value};
}

/// A Pcg64's whole state: four 64-bit words (state and increment, high word first); a
/// corrupt state (an even increment) is refused. G: const Pcg64 (writing) or Pcg64.
template <class Io, class G>
void pcg64_fields(Io& io, G& g) {
  std::uint64_t words[4] = {g.state_hi(), g.state_lo(), g.inc_hi(), g.inc_lo()};
  for (std::uint64_t& word : words) io.pod(word);
  PGGPM_FIELD_ENSURE(io, (words[3] & 1u) == 1u, "%s: corrupt random generator state (even increment)", io.what());
  if constexpr (Io::kReading) g = Pcg64::from_state(words[0], words[1], words[2], words[3]);
}

namespace detail {
// A part's record: its save() / load(record) members, or free save(part) / load(part,
// record) found by argument-dependent lookup (gp::SparseOnlineGP's, gp/sparse_online_gp_io.hpp).
template <class Part, class = void>
struct has_member_save : std::false_type {};
template <class Part>
struct has_member_save<Part, std::void_t<decltype(std::declval<const Part&>().save())>> : std::true_type {};

template <class Part>
std::string save_part(const Part& part) {
  if constexpr (has_member_save<Part>::value) return part.save();
  else return save(part);
}
template <class Part>
void load_part(Part& part, std::string_view record) {
  if constexpr (has_member_save<Part>::value) part.load(record);
  else load(part, record);
}
}  // namespace detail

/// A record's (tag, version).
struct RecordForm {
  const char* tag;
  std::uint32_t version;
};

class FieldWriter {
 public:
  static constexpr bool kReading = false;

  FieldWriter(const char* tag, std::uint32_t version, const char* what = "")
      : own_(std::in_place, tag, version), w_(*own_), version_(version), what_(what) {}
  /// Fields written into another record's writer (an environment's part of a record).
  explicit FieldWriter(BinaryWriter& w) : w_(w), version_(0), what_("") {}
  FieldWriter(const FieldWriter&) = delete;
  FieldWriter& operator=(const FieldWriter&) = delete;

  const char* what() const { return what_; }
  std::uint32_t version() const { return version_; }

  /// Numbers, in order: pod(a, b, io::stored_as<std::int64_t>(n)).
  template <class... T>
  void pod(const T&... values) {
    (put(values), ...);
  }
  /// Numbers that must equal this object's (dimensions, a configuration's fingerprint),
  /// stored as Stored. Reading compares them and, on a mismatch, reports `message`: a
  /// printf format given the stored values and then this object's, each as long long.
  template <class Stored, class... T>
  void same(const char*, const T&... mine) {
    (w_.pod(static_cast<Stored>(mine)), ...);
  }
  void boolean(const bool& value) { w_.boolean(value); }
  /// A matrix (or a block of one: writing and reading keep its size).
  template <class M>
  void matrix(const M& m, Eigen::Index = -1, Eigen::Index = -1) {
    w_.matrix(m);
  }
  template <class... M>
  void block(const M&... m) {
    (w_.matrix(m), ...);
  }
  template <class... G>
  void rng(const G&... g) {
    (pcg64_fields(*this, g), ...);
  }
  /// A nested record: part.save().
  template <class... Part>
  void record(const Part&... parts) {
    (w_.record(detail::save_part(parts)), ...);
  }
  /// The last field, a nested record loaded in place (after the rest is checked).
  template <class Part>
  void last_record(const Part& part) {
    w_.record(detail::save_part(part));
  }
  /// A flag, then part's record if it is not empty.
  template <class Part>
  void optional_record(const Part& part) {
    w_.boolean(!part.empty());
    if (!part.empty()) w_.record(part.save());
  }
  /// A nested record already built (a string).
  void bytes_record(const std::string& r) { w_.record(r); }
  /// An environment's state (its save(BinaryWriter&)), inline.
  template <class Part>
  void inline_part(const Part& part) {
    part.save(w_);
  }

  std::string finish() { return w_.finish(); }

 private:
  template <class T>
  void put(const T& value) {
    w_.pod(value);
  }
  template <class Stored, class T>
  void put(const StoredAs<Stored, T>& f) {
    w_.pod(static_cast<Stored>(f.value));
  }

  std::optional<BinaryWriter> own_;
  BinaryWriter& w_;
  std::uint32_t version_;
  const char* what_;
};

class FieldReader {
 public:
  static constexpr bool kReading = true;

  FieldReader(std::string_view record, RecordForm form, const char* what)
      : own_(std::in_place, record, form.tag, form.version, what), r_(*own_), version_(form.version) {}
  /// Fields read from another record's reader (an environment's part of a record).
  explicit FieldReader(BinaryReader& r) : r_(r), version_(0) {}
  FieldReader(const FieldReader&) = delete;
  FieldReader& operator=(const FieldReader&) = delete;
  /// Reads `form`, or the earlier `old` form (another tag or version) of the same type.
  FieldReader(std::string_view record, RecordForm form, RecordForm old, const char* what)
      : FieldReader(record, form, {old}, what) {}
  /// Reads `form`, or the first of the earlier forms `old` the record names.
  FieldReader(std::string_view record, RecordForm form, std::initializer_list<RecordForm> old, const char* what)
      : FieldReader(record, named_form(record, form, old), what) {}

  const char* what() const { return r_.what(); }
  std::uint32_t version() const { return version_; }
  BinaryReader& reader() { return r_; }

  template <class... T>
  void pod(T&&... values) {
    (get(std::forward<T>(values)), ...);
  }
  template <class Stored, class... T>
  void same(const char* message, const T&... mine) {
    const std::array<Stored, sizeof...(T)> stored{read_one<Stored, T>()...};  // in order
    report_difference(message, stored, std::index_sequence_for<T...>{}, mine...);
  }
  void boolean(bool& value) { value = r_.boolean(); }
  template <class Derived>
  void matrix(Eigen::PlainObjectBase<Derived>& m, Eigen::Index rows = -1, Eigen::Index cols = -1) {
    r_.matrix(m, rows, cols);
  }
  template <class... B>
  void block(B&&... b) {
    (r_.matrix_into(b), ...);
  }
  template <class... G>
  void rng(G&... g) {
    (pcg64_fields(*this, g), ...);
  }
  template <class... Part>
  void record(Part&... parts) {
    (detail::load_part(parts, r_.record()), ...);
  }
  template <class Part>
  void last_record(Part& part) {
    const std::string_view r = r_.record();
    r_.expect_end();
    detail::load_part(part, r);
  }
  template <class Part>
  void optional_record(Part& part) {
    if (r_.boolean()) part.load(r_.record());
    else part.clear();
  }
  void bytes_record(std::string& r) { r = std::string(r_.record()); }
  template <class Part>
  void inline_part(Part& part) {
    part.load(r_);
  }

  void expect_end() const { r_.expect_end(); }

 private:
  template <class Stored, class>
  Stored read_one() {
    return r_.pod<Stored>();
  }
  template <class Stored, std::size_t N, std::size_t... I, class... T>
  void report_difference(const char* message, const std::array<Stored, N>& stored, std::index_sequence<I...>,
                         const T&... mine) const {
    if (((stored[I] == static_cast<Stored>(mine)) && ...)) return;
    ::pggpm::detail::raise(__FILE__, __LINE__, message, static_cast<long long>(stored[I])...,
                           static_cast<long long>(mine)...);
  }
  template <class T>
  void get(T& value) {
    value = r_.pod<T>();
  }
  template <class Stored, class T>
  void get(StoredAs<Stored, T> f) {
    f.value = static_cast<T>(r_.pod<Stored>());
  }

  // The first of the earlier forms `old` the header names; anything else is read as the
  // current form and gets its messages.
  static RecordForm named_form(std::string_view record, RecordForm form, std::initializer_list<RecordForm> old) {
    for (const RecordForm& o : old) {
      if (names_old(record, form, o)) return o;
    }
    return form;
  }
  // Whether the header names the old form: its tag (when the tags differ), or its version.
  static bool names_old(std::string_view record, RecordForm form, RecordForm old) {
    if (record.size() < kHeaderSize) return false;
    if (std::memcmp(form.tag, old.tag, 4) != 0) return std::memcmp(record.data() + 8, old.tag, 4) == 0;
    std::uint32_t version;
    std::memcpy(&version, record.data() + 12, 4);
    return std::memcmp(record.data() + 8, old.tag, 4) == 0 && version == old.version;
  }

  std::optional<BinaryReader> own_;
  BinaryReader& r_;
  std::uint32_t version_;
};

/// obj as its record: T::kTag, T::kVersion, T::fields(io, obj).
template <class T>
std::string save_record(const T& obj) {
  FieldWriter w(T::kTag, T::kVersion);
  T::fields(w, obj);
  return w.finish();
}

template <class T>
void load_record_from(T& obj, FieldReader& r) {
  T tmp(obj);
  T::fields(r, tmp);
  r.expect_end();
  obj = std::move(tmp);
}

/// Reads obj's record into a copy of obj, which obj takes once all of it is read and
/// checked (a refused record leaves obj unchanged). With `old`, that earlier form of the
/// record is read too.
template <class T>
void load_record(T& obj, std::string_view record, const char* what) {
  FieldReader r(record, RecordForm{T::kTag, T::kVersion}, what);
  load_record_from(obj, r);
}
template <class T>
void load_record(T& obj, std::string_view record, RecordForm old, const char* what) {
  FieldReader r(record, RecordForm{T::kTag, T::kVersion}, old, what);
  load_record_from(obj, r);
}
}  // namespace pggpm::io
