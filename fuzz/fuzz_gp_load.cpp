// SPDX-License-Identifier: MIT
// SparseOnlineGP::load on arbitrary bytes, as given and re-sealed (length and checksum
// rewritten, so the fuzzer reaches the fields). A record that loads must predict finite
// values, save a record that loads again and keep both after one more add()
// (tests/support/record_mutation.hpp); anything else aborts.
#include <cstdio>
#include <cstdlib>

#include "fuzz_common.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/gp/sparse_online_gp.hpp"
#include "pggpm/gp/sparse_online_gp_io.hpp"
#include "record_mutation.hpp"

namespace {
using GP = pggpm::gp::SparseOnlineGP<3, 1>;

pggpm::gp::SparseOnlineGPConfig config() {
  pggpm::gp::SparseOnlineGPConfig c;
  c.budget = 16;
  return c;
}

void check(const std::string& record) {
  if (!pggpm::test::budgets_at_most(record, 1000)) return;  // a model beyond the 1 GB malloc limit
  GP g(config());
  try {
    pggpm::gp::load(g, record);
  } catch (const pggpm::Error&) {
    return;
  }
  const std::string why = pggpm::test::gp_property_failure(
      g, [](const GP& m) { return pggpm::gp::save(m); }, [](GP& m, const std::string& r) { pggpm::gp::load(m, r); });
  if (!why.empty()) {
    std::fprintf(stderr, "fuzz_gp_load: %s\n", why.c_str());
    std::abort();
  }
}
}  // namespace

std::string seed() {
  GP g(config());
  pggpm::Pcg64 rng(pggpm::SeedSequence(1, {}));
  for (int i = 0; i < 24; ++i) {
    Eigen::Vector4d x;
    for (int k = 0; k < 4; ++k) x[k] = rng.uniform(-3.0, 3.0);
    if (g.add(x, x.head<3>() * 0.5).refactorization_failed()) std::abort();
  }
  return pggpm::gp::save(g);
}

void consume(std::string_view data) {
  const std::string record(data);
  check(record);
  check(pggpm::test::resealed(record));
}
