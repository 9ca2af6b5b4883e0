// SPDX-License-Identifier: MIT
#pragma once
// Random numbers, identical to NumPy's where gymnasium uses them.
//
// `SeedSequence` is a port of numpy.random.SeedSequence (entropy pool of four 32-bit
// words, hashmix/mix, optional spawn key), and `Pcg64` of numpy.random.PCG64 (128-bit
// LCG, XSL-RR output) seeded from it. `Pcg64(seed)` therefore equals
// `np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))` as gymnasium's
// `seeding.np_random(seed)` builds it: `next_u64` equals `bit_generator.random_raw()`,
// `next_double` equals `Generator.random()` and `uniform(lo, hi)` equals
// `Generator.uniform(lo, hi)`, bit for bit.
//
// `normal` (Box–Muller, one value per two draws, no cached state) and `below`
// (Lemire's multiply-and-reject) are pggpm's own: they do not match NumPy's ziggurat or
// `integers`, but they are fully specified here, so results are identical on every
// compiler and platform (standard-library distributions are not).
//
// The generator's whole state is four 64-bit words (state_hi() ... inc_lo(), from_state);
// io/rng_record.hpp saves and restores it exactly.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/fp.hpp"

namespace pggpm {

/// numpy.random.SeedSequence for an integer seed and an optional spawn key.
class SeedSequence {
 public:
  static constexpr int kPoolSize = 4;

  explicit SeedSequence(std::uint64_t seed, std::initializer_list<std::uint32_t> spawn_key = {})
      : SeedSequence(seed, spawn_key.begin(), spawn_key.size()) {}

  SeedSequence(std::uint64_t seed, const std::uint32_t* spawn_key, std::size_t spawn_key_size) {
    // Assembled entropy: the seed as little-endian 32-bit words (0 -> one word), padded
    // to the pool size with zeros when a spawn key follows, then the spawn key.
    std::uint32_t entropy[kPoolSize + 64];
    std::size_t n = 0;
    entropy[n++] = static_cast<std::uint32_t>(seed);
    if ((seed >> 32) != 0) entropy[n++] = static_cast<std::uint32_t>(seed >> 32);
    PGGPM_ENSURE(spawn_key_size <= 64, "SeedSequence: spawn key of %zu words (at most 64)", spawn_key_size);
    if (spawn_key_size > 0)
      while (n < kPoolSize) entropy[n++] = 0;
    for (std::size_t i = 0; i < spawn_key_size; ++i) entropy[n++] = spawn_key[i];
    mix_entropy(entropy, n);
  }

  /// The first `n` 32-bit words of numpy's `generate_state(n, np.uint32)`.
  void generate_state(std::uint32_t* out, std::size_t n) const {
    std::uint32_t hash_const = kInitB;
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t value = pool_[i % kPoolSize];
      value ^= hash_const;
      hash_const *= kMultB;
      value *= hash_const;
      value ^= value >> kXShift;
      out[i] = value;
    }
  }

  /// numpy's `generate_state(n, np.uint64)`: pairs of 32-bit words, low word first.
  void generate_state64(std::uint64_t* out, std::size_t n) const {
    std::uint32_t words[16];
    PGGPM_ENSURE(n <= 8, "SeedSequence: at most 8 64-bit words per call (asked %zu)", n);
    generate_state(words, 2 * n);
    for (std::size_t i = 0; i < n; ++i)
      out[i] = static_cast<std::uint64_t>(words[2 * i]) | (static_cast<std::uint64_t>(words[2 * i + 1]) << 32);
  }

  const std::uint32_t* pool() const { return pool_; }

 private:
  static constexpr std::uint32_t kInitA = 0x43b0d7e5u;
  static constexpr std::uint32_t kMultA = 0x931e8875u;
  static constexpr std::uint32_t kInitB = 0x8b51f9ddu;
  static constexpr std::uint32_t kMultB = 0x58f38dedu;
  static constexpr std::uint32_t kMixMultL = 0xca01f9ddu;
  static constexpr std::uint32_t kMixMultR = 0x4973f715u;
  static constexpr int kXShift = 16;

  static std::uint32_t hashmix(std::uint32_t value, std::uint32_t& hash_const) {
    value ^= hash_const;
    hash_const *= kMultA;
    value *= hash_const;
    value ^= value >> kXShift;
    return value;
  }

  static std::uint32_t mix(std::uint32_t x, std::uint32_t y) {
    std::uint32_t result = kMixMultL * x - kMixMultR * y;
    result ^= result >> kXShift;
    return result;
  }

  void mix_entropy(const std::uint32_t* entropy, std::size_t n) {
    std::uint32_t hash_const = kInitA;
    for (std::size_t i = 0; i < kPoolSize; ++i) pool_[i] = hashmix(i < n ? entropy[i] : 0u, hash_const);
    for (std::size_t src = 0; src < kPoolSize; ++src)
      for (std::size_t dst = 0; dst < kPoolSize; ++dst)
        if (src != dst) pool_[dst] = mix(pool_[dst], hashmix(pool_[src], hash_const));
    for (std::size_t src = kPoolSize; src < n; ++src)
      for (std::size_t dst = 0; dst < kPoolSize; ++dst) pool_[dst] = mix(pool_[dst], hashmix(entropy[src], hash_const));
  }

  std::uint32_t pool_[kPoolSize] = {};
};

/// numpy.random.PCG64 (a UniformRandomBitGenerator) with NumPy's double transforms.
class Pcg64 {
 public:
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }

  /// Same stream as np.random.PCG64(np.random.SeedSequence(seed)).
  explicit Pcg64(std::uint64_t seed = 0) : Pcg64(SeedSequence(seed)) {}

  /// An independent child stream: SeedSequence(seed, spawn_key=spawn_key).
  Pcg64(std::uint64_t seed, std::initializer_list<std::uint32_t> spawn_key) : Pcg64(SeedSequence(seed, spawn_key)) {}

  explicit Pcg64(const SeedSequence& seq) {
    std::uint64_t words[4];
    seq.generate_state64(words, 4);
    // numpy: initstate = words[0]:words[1] (high:low), initseq = words[2]:words[3].
    U128 initstate{words[0], words[1]};
    U128 initseq{words[2], words[3]};
    state_ = U128{0, 0};
    inc_ = U128{(initseq.hi << 1) | (initseq.lo >> 63), (initseq.lo << 1) | 1u};
    step();
    state_ = add(state_, initstate);
    step();
  }

  /// One raw 64-bit output (numpy's random_raw).
  std::uint64_t next_u64() {
    step();
    const std::uint64_t x = state_.hi ^ state_.lo;
    const unsigned rot = static_cast<unsigned>(state_.hi >> 58);
    return (x >> rot) | (x << ((64u - rot) & 63u));
  }
  result_type operator()() { return next_u64(); }

  /// Uniform double in [0, 1) with 53 random bits (numpy's Generator.random()).
  double next_double() { return static_cast<double>(next_u64() >> 11) * (1.0 / 9007199254740992.0); }

  /// numpy's Generator.uniform(lo, hi): lo + (hi - lo) * next_double(), the product
  /// rounded before the addition as in NumPy (never an FMA).
  double uniform(double lo, double hi) { return lo + fp::round_product((hi - lo) * next_double()); }

  /// Standard normal by Box–Muller (two draws per value, nothing cached).
  double normal() {
    const double u1 = 1.0 - next_double();  // (0, 1]
    const double u2 = next_double();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586476925 * u2);
  }

  /// Unbiased integer in [0, n), n > 0 (Lemire's multiply-and-reject).
  std::uint64_t below(std::uint64_t n) {
    PGGPM_ASSERT(n > 0);
    std::uint64_t hi, lo;
    mul64(next_u64(), n, hi, lo);
    if (lo < n) {
      const std::uint64_t threshold = (0 - n) % n;
      while (lo < threshold) mul64(next_u64(), n, hi, lo);
    }
    return hi;
  }

  /// Advances the stream by `delta` outputs in O(log delta) (numpy's PCG64.advance).
  void advance(std::uint64_t delta) {
    U128 acc_mult{0, 1}, acc_plus{0, 0};
    U128 cur_mult = kMultiplier, cur_plus = inc_;
    while (delta > 0) {
      if (delta & 1u) {
        acc_mult = mul(acc_mult, cur_mult);
        acc_plus = add(mul(acc_plus, cur_mult), cur_plus);
      }
      cur_plus = mul(add(cur_mult, U128{0, 1}), cur_plus);
      cur_mult = mul(cur_mult, cur_mult);
      delta >>= 1;
    }
    state_ = add(mul(acc_mult, state_), acc_plus);
  }

  /// The generator with exactly this state and increment (the words state_hi() ...
  /// inc_lo() return). The increment must be odd, as every PCG64 increment is.
  static Pcg64 from_state(std::uint64_t state_hi, std::uint64_t state_lo, std::uint64_t inc_hi, std::uint64_t inc_lo) {
    PGGPM_ENSURE((inc_lo & 1u) == 1u, "Pcg64::from_state: the increment must be odd");
    Pcg64 g;
    g.state_ = U128{state_hi, state_lo};
    g.inc_ = U128{inc_hi, inc_lo};
    return g;
  }

  /// The 128-bit state and increment as (high, low) words, as numpy's `state` dict shows them.
  std::uint64_t state_hi() const { return state_.hi; }
  std::uint64_t state_lo() const { return state_.lo; }
  std::uint64_t inc_hi() const { return inc_.hi; }
  std::uint64_t inc_lo() const { return inc_.lo; }

  friend bool operator==(const Pcg64& a, const Pcg64& b) {
    return a.state_.hi == b.state_.hi && a.state_.lo == b.state_.lo && a.inc_.hi == b.inc_.hi && a.inc_.lo == b.inc_.lo;
  }
  friend bool operator!=(const Pcg64& a, const Pcg64& b) { return !(a == b); }

 private:
  struct U128 {
    std::uint64_t hi, lo;
  };

  static constexpr U128 kMultiplier{0x2360ed051fc65da4ull, 0x4385df649fccf645ull};

  static void mul64(std::uint64_t a, std::uint64_t b, std::uint64_t& hi, std::uint64_t& lo) {
    const std::uint64_t a_lo = a & 0xffffffffu, a_hi = a >> 32;
    const std::uint64_t b_lo = b & 0xffffffffu, b_hi = b >> 32;
    const std::uint64_t p0 = a_lo * b_lo, p1 = a_lo * b_hi, p2 = a_hi * b_lo, p3 = a_hi * b_hi;
    const std::uint64_t mid = (p0 >> 32) + (p1 & 0xffffffffu) + (p2 & 0xffffffffu);
    lo = (mid << 32) | (p0 & 0xffffffffu);
    hi = p3 + (p1 >> 32) + (p2 >> 32) + (mid >> 32);
  }
  static U128 add(U128 a, U128 b) {
    const std::uint64_t lo = a.lo + b.lo;
    return U128{a.hi + b.hi + (lo < a.lo ? 1u : 0u), lo};
  }
  static U128 mul(U128 a, U128 b) {
    U128 r;
    mul64(a.lo, b.lo, r.hi, r.lo);
    r.hi += a.hi * b.lo + a.lo * b.hi;
    return r;
  }
  void step() { state_ = add(mul(state_, kMultiplier), inc_); }

  U128 state_{0, 0};
  U128 inc_{0, 1};
};

}  // namespace pggpm
