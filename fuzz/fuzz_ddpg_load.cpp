// SPDX-License-Identifier: MIT
// DDPG::load (and the MLP and Adam records nested in it) on arbitrary bytes.
#include "fuzz_common.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/rl/ddpg.hpp"

namespace {
pggpm::rl::DDPGConfig config() {
  pggpm::rl::DDPGConfig c;
  c.actor_hidden = {8};
  c.critic_hidden = {8};
  c.batch_size = 4;
  return c;
}
pggpm::rl::DDPG<float> agent() {
  pggpm::Pcg64 rng(pggpm::SeedSequence(1, {}));
  return pggpm::rl::DDPG<float>(3, Eigen::VectorXd::Constant(1, -2), Eigen::VectorXd::Constant(1, 2), config(), rng);
}
}  // namespace

std::string seed() { return agent().save(); }

void consume(std::string_view data) {
  auto a = agent();
  try {
    a.load(data);
    Eigen::Matrix<float, 1, 1> action;
    a.act(Eigen::Vector3f::Zero(), action);
  } catch (const pggpm::Error&) {
  }
}
