// SPDX-License-Identifier: MIT
// A Pcg64 through a binary record (io/rng_record.hpp): the stream continues exactly, and a
// corrupt state is refused.
#include "pggpm/io/rng_record.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

TEST(Pcg64Record, SaveLoadRestoresTheStreamExactly) {
  pggpm::Pcg64 g(99);
  for (int i = 0; i < 10; ++i) g.next_u64();
  pggpm::io::BinaryWriter w("RNG_", 1);
  pggpm::io::write_pcg64(w, g);
  const std::string rec = w.finish();
  pggpm::io::BinaryReader r(rec, "RNG_", 1, "rng");
  pggpm::Pcg64 h = pggpm::io::read_pcg64(r);
  r.expect_end();
  EXPECT_EQ(g, h);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(g.next_u64(), h.next_u64());
}

TEST(Pcg64Record, EvenIncrementIsRefused) {
  pggpm::io::BinaryWriter w("RNG_", 1);
  for (std::uint64_t word : {1ull, 2ull, 3ull, 4ull}) w.pod(word);  // increment 3·2⁶⁴ + 4: even
  const std::string rec = w.finish();
  pggpm::io::BinaryReader r(rec, "RNG_", 1, "rng");
  EXPECT_THROW(pggpm::io::read_pcg64(r), pggpm::Error);
}

}  // namespace
