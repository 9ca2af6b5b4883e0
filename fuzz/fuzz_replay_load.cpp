// SPDX-License-Identifier: MIT
// ReplayBuffer::load on arbitrary bytes.
#include "fuzz_common.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/rl/replay_buffer.hpp"

std::string seed() {
  pggpm::rl::ReplayBuffer<float> b(3, 1, 32);
  for (int i = 0; i < 40; ++i)
    b.add(Eigen::Vector3d::Constant(i), Eigen::Matrix<double, 1, 1>(0.5), -1.0 * i, Eigen::Vector3d::Constant(i + 1),
          i % 7 == 0);
  return b.save();
}

void consume(std::string_view data) {
  pggpm::rl::ReplayBuffer<float> b(3, 1, 32);
  try {
    b.load(data);
    if (!b.empty()) {
      pggpm::Pcg64 rng(pggpm::SeedSequence(2, {}));
      pggpm::rl::ReplayBatch<float> batch(3, 1, 4);
      b.sample(rng, batch);
    }
  } catch (const pggpm::Error&) {
  }
}
