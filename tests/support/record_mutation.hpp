// SPDX-License-Identifier: MIT
#pragma once
// Records mutated field by field, and what a loaded GP must then do. Shared by the
// googletest suites (tests/gp/test_record_bounds.cpp) and the libFuzzer targets
// (fuzz/fuzz_gp_load.cpp, fuzz/fuzz_transition_reward_gp_load.cpp); no googletest here.
//
//   resealed(rec)             the record with its length and checksum rewritten, so only
//                             the edited fields are wrong (a re-sealed record);
//   resealed_nested(rec)      the same for every nested record first (innermost last
//                             found: records nest one level in the GP models);
//   for_each_mutation(rec, f) f(mutated) for every byte offset of the payload and every
//                             value of kMutationValues written there (8 bytes: the largest
//                             finite doubles, the loaders' bounds, the extreme integers;
//                             1 byte: 0, 1, 2, 0xff), each re-sealed;
//   random_transitions(seed, n)  transitions to fit the TransitionRewardGP<3, 1> on;
//   gp_property_failure(gp)   "" if a loaded GP predicts finite means and variances, saves
//                             a record that loads again, and after one more add() (which
//                             may refuse its sample) still does both; else what failed.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/io/record.hpp"

namespace pggpm::test {

/// The record with its payload length and checksum rewritten (also a nested record's,
/// when `at` is the offset of its first byte and `size` its length).
inline std::string resealed(std::string rec, std::size_t at = 0, std::size_t size = std::string::npos) {
  if (size == std::string::npos) size = rec.size() - at;
  if (size < io::kHeaderSize + io::kChecksumSize || at + size > rec.size()) return rec;
  const std::uint64_t payload = size - io::kHeaderSize - io::kChecksumSize;
  std::memcpy(&rec[at + io::kHeaderSize - 8], &payload, 8);
  const std::uint64_t h = io::fnv1a64(rec.data() + at, size - io::kChecksumSize);
  std::memcpy(&rec[at + size - io::kChecksumSize], &h, 8);
  return rec;
}

/// resealed() of every nested record of `rec` (a length field followed by a record's
/// magic), then of `rec` itself: a record whose fields were edited anywhere, nested
/// parts included, with only those fields wrong.
inline std::string resealed_nested(std::string rec) {
  const std::string_view magic(io::kMagic, sizeof(io::kMagic));
  for (std::size_t p = rec.find(magic, io::kHeaderSize + 8); p != std::string::npos; p = rec.find(magic, p + 1)) {
    std::uint64_t size = 0;
    std::memcpy(&size, &rec[p - 8], 8);
    if (size <= rec.size() - io::kChecksumSize - p) rec = resealed(rec, p, static_cast<std::size_t>(size));
  }
  return resealed(rec);
}

/// The budget a "SOGP" record states (-1 if it cannot be read so far). The loader builds
/// a model of that budget before it reads the rest (up to
/// SparseOnlineGPSettings::kMaxModelBytes, as construction allows), so the fuzz targets
/// skip records stating more than they can allocate under libFuzzer's malloc limit.
inline std::int64_t stated_budget(std::string_view gp_record) {
  try {
    io::BinaryReader r(gp_record, "SOGP", 1, "GP model");
    for (int i = 0; i < 3; ++i) (void)r.pod<std::int64_t>();  // dimensions
    (void)r.pod<std::uint8_t>();                              // scalar width
    (void)r.pod<double>();                                    // signal variance
    Eigen::VectorXd length_scales;
    r.matrix(length_scales);
    for (int i = 0; i < 3; ++i) (void)r.pod<double>();  // noise, jitter, novelty threshold
    return r.pod<std::int64_t>();
  } catch (const Error&) {
    return -1;
  }
}

/// Whether every "SOGP" record nested in `rec` (or `rec` itself) states a budget of at
/// most `max_budget`.
inline bool budgets_at_most(const std::string& rec, std::int64_t max_budget) {
  if (stated_budget(rec) > max_budget) return false;
  const std::string_view magic(io::kMagic, sizeof(io::kMagic));
  for (std::size_t p = rec.find(magic, 1); p != std::string::npos && p >= 8; p = rec.find(magic, p + 1)) {
    std::uint64_t size = 0;
    std::memcpy(&size, &rec[p - 8], 8);
    if (size <= rec.size() - p && stated_budget(std::string_view(rec).substr(p, size)) > max_budget) return false;
  }
  return true;
}

/// The 8-byte values a mutation writes: doubles at the edges of the finite range and
/// of the loaders' bounds (√max, max^(1/4), the kernel's and config's limits), and
/// integers at the edges of int64 and of the counters' and sizes' bounds.
struct MutationValues {
  double doubles[16];
  std::int64_t integers[8];
};

inline MutationValues mutation_values() {
  const double max = std::numeric_limits<double>::max();
  return {{max, -max, std::sqrt(max), -std::sqrt(max), std::sqrt(std::sqrt(max)), 1 / std::sqrt(std::sqrt(max)),
           std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(), 1e12, -1e12, 1e6, 1e-6, 1e-2,
           0.0, -0.0, -1.0},
          {std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::min(), -1, 0, 1, 499, 100000,
           std::numeric_limits<std::int64_t>::max() - 1}};
}

/// f(mutated record) for every payload offset of `rec` and every mutation value (8-byte
/// values where 8 bytes fit, then the 1-byte ones), re-sealed. `begin`/`end` limit the
/// offsets (relative to the record's start).
template <class F>
void for_each_mutation(const std::string& rec, F&& f, std::size_t begin = io::kHeaderSize,
                       std::size_t end = std::string::npos) {
  if (end == std::string::npos) end = rec.size() - io::kChecksumSize;
  const MutationValues v = mutation_values();
  for (std::size_t at = begin; at < end; ++at) {
    if (at + 8 <= end) {
      for (double d : v.doubles) {
        std::string m = rec;
        std::memcpy(&m[at], &d, 8);
        f(resealed(m));
      }
      for (std::int64_t i : v.integers) {
        std::string m = rec;
        std::memcpy(&m[at], &i, 8);
        f(resealed(m));
      }
    }
    for (unsigned char b : {0x00, 0x01, 0x02, 0xff}) {
      std::string m = rec;
      m[at] = static_cast<char>(b);
      f(resealed(m));
    }
  }
}

/// "" if `gp` (a loaded model) predicts finite values at a few inputs, saves a record
/// that `load_again` accepts, and keeps both after one add(); else what failed.
/// `probe(gp)` returns false if a prediction is not finite; `save_load(gp)` throws if the
/// saved record does not load again; `add(gp)` makes one update (it may throw
/// pggpm::Error: a refused sample).
template <class GP, class Probe, class SaveLoad, class Add>
std::string model_property_failure(GP& gp, Probe&& probe, SaveLoad&& save_load, Add&& add) {
  if (!probe(gp)) return "a prediction of the loaded model is not finite";
  try {
    save_load(gp);
  } catch (const Error& e) {
    return std::string("the loaded model's record does not load again: ") + e.what();
  }
  try {
    add(gp);
  } catch (const Error&) {
    return "";  // the sample was refused; the model is unchanged
  }
  if (!probe(gp)) return "a prediction after one more add() is not finite";
  try {
    save_load(gp);
  } catch (const Error& e) {
    return std::string("after one more add(), the record does not load again: ") + e.what();
  }
  return "";
}

/// model_property_failure for a SparseOnlineGP (gp/sparse_online_gp_io.hpp's save/load):
/// predictions at the origin, at every basis point and far away; one add() at the origin
/// with a target one unit above the prior mean.
template <class GP, class SaveFn, class LoadFn>
std::string gp_property_failure(GP& gp, SaveFn&& save, LoadFn&& load) {
  using Input = typename GP::Input;
  using Output = typename GP::Output;
  const auto probe = [](const GP& g) {
    Output mean(g.output_dim());
    Input x = Input::Zero(g.input_dim());
    if (!std::isfinite(g.predict(x, mean)) || !mean.allFinite()) return false;
    for (Eigen::Index i = 0; i < g.size(); ++i) {
      x = g.basis().row(i).transpose();
      if (!std::isfinite(g.predict(x, mean)) || !mean.allFinite()) return false;
    }
    x.setConstant(1e3);
    return std::isfinite(g.predict(x, mean)) && mean.allFinite();
  };
  const auto save_load = [&](const GP& g) {
    GP back(g.config(), g.state_dim(), g.action_dim(), g.output_dim());
    load(back, save(g));
  };
  const auto add = [](GP& g) {
    const Input x = Input::Zero(g.input_dim());
    const Output y = g.prior_mean().array() + 1;
    (void)g.add(x, y);
  };
  return model_property_failure(gp, probe, save_load, add);
}

/// n random transitions of a 3-dimensional state and one action (s' = 0.9 s plus 0.1 a
/// in the last entry, r = −|s|²), to fit the TransitionRewardGP<3, 1> whose records are
/// mutated.
struct RandomTransitions {
  Eigen::Matrix<double, 3, Eigen::Dynamic> s, next;
  Eigen::Matrix<double, 1, Eigen::Dynamic> a;
  Eigen::VectorXd r;
};

inline RandomTransitions random_transitions(std::uint64_t seed, Eigen::Index n) {
  Pcg64 rng(SeedSequence(seed, {}));
  RandomTransitions t{Eigen::Matrix<double, 3, Eigen::Dynamic>(3, n), Eigen::Matrix<double, 3, Eigen::Dynamic>(3, n),
                      Eigen::Matrix<double, 1, Eigen::Dynamic>(1, n), Eigen::VectorXd(n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) t.s(k, i) = rng.uniform(-1.0, 1.0);
    t.a(0, i) = rng.uniform(-2.0, 2.0);
    t.next.col(i) = t.s.col(i) * 0.9;
    t.next(2, i) += 0.1 * t.a(0, i);
    t.r[i] = -t.s.col(i).squaredNorm();
  }
  return t;
}

}  // namespace pggpm::test
