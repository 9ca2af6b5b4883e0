// SPDX-License-Identifier: MIT
#pragma once
// A Pcg64's whole state (four 64-bit words: state and increment, high word first) in a
// binary record, restored exactly. Here rather than in core/rng.hpp so that core depends
// on nothing else in pggpm.

#include <cstdint>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/io/binary.hpp"

namespace pggpm::io {

inline void write_pcg64(BinaryWriter& w, const Pcg64& g) {
  w.pod(g.state_hi());
  w.pod(g.state_lo());
  w.pod(g.inc_hi());
  w.pod(g.inc_lo());
}

/// Reads what write_pcg64 wrote; a corrupt state (an even increment) is refused.
inline Pcg64 read_pcg64(BinaryReader& r) {
  const auto state_hi = r.pod<std::uint64_t>();
  const auto state_lo = r.pod<std::uint64_t>();
  const auto inc_hi = r.pod<std::uint64_t>();
  const auto inc_lo = r.pod<std::uint64_t>();
  PGGPM_ENSURE((inc_lo & 1u) == 1u, "%s: corrupt random generator state (even increment)", r.what());
  return Pcg64::from_state(state_hi, state_lo, inc_hi, inc_lo);
}

}  // namespace pggpm::io
