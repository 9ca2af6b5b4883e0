// SPDX-License-Identifier: MIT
// SparseOnlineGP::load on arbitrary bytes.
#include "fuzz_common.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/gp/sparse_online_gp.hpp"
#include "pggpm/gp/sparse_online_gp_io.hpp"

namespace {
pggpm::gp::SparseOnlineGPConfig config() {
  pggpm::gp::SparseOnlineGPConfig c;
  c.budget = 16;
  return c;
}
}  // namespace

std::string seed() {
  pggpm::gp::SparseOnlineGP<3, 1> g(config());
  pggpm::Pcg64 rng(pggpm::SeedSequence(1, {}));
  for (int i = 0; i < 24; ++i) {
    Eigen::Vector4d x;
    for (int k = 0; k < 4; ++k) x[k] = rng.uniform(-3.0, 3.0);
    if (g.add(x, x.head<3>() * 0.5).refactorization_failed()) std::abort();
  }
  return pggpm::gp::save(g);
}

void consume(std::string_view data) {
  pggpm::gp::SparseOnlineGP<3, 1> g(config());
  try {
    pggpm::gp::load(g, data);
    Eigen::Matrix<double, 3, 1> mean;
    g.predict(Eigen::Vector4d::Zero(), mean);  // a loaded model must be usable
  } catch (const pggpm::Error&) {
  }
}
