// SparseOnlineGP::load on arbitrary bytes.
#include "fuzz_common.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/gp/sparse_online_gp.hpp"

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
    g.add(x, x.head<3>() * 0.5);
  }
  return g.save();
}

void consume(std::string_view data) {
  pggpm::gp::SparseOnlineGP<3, 1> g(config());
  try {
    g.load(data);
    Eigen::Matrix<double, 3, 1> mean;
    g.predict(Eigen::Vector4d::Zero(), mean);  // a loaded model must be usable
  } catch (const pggpm::Error&) {
  }
}
