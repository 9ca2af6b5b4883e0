// SPDX-License-Identifier: MIT
// FrozenPolicy::from_record (the embedded loader: no exceptions, no allocation) on
// arbitrary bytes, into caller-owned storage.
#include <vector>

#include "fuzz_common.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/nn/freeze.hpp"
#include "pggpm/rl/ddpg.hpp"

std::string seed() {
  pggpm::rl::DDPGConfig c;
  c.actor_hidden = {16, 8};
  c.critic_hidden = {8};
  pggpm::Pcg64 rng(pggpm::SeedSequence(1, {}));
  const Eigen::VectorXd low = Eigen::VectorXd::Constant(1, -2), high = Eigen::VectorXd::Constant(1, 2);
  pggpm::rl::DDPG<float> agent(3, low, high, c, rng);
  return pggpm::nn::save_policy(pggpm::nn::freeze(agent.actor(), low, high));
}

void consume(std::string_view data) {
  pggpm::nn::PolicyStatus status;
  const std::size_t need = pggpm::nn::FrozenPolicy::required_storage(data, &status);
  if (need == 0 || need > (std::size_t{1} << 22)) return;
  std::vector<float, Eigen::aligned_allocator<float>> storage(need + 16);
  float* aligned =
      reinterpret_cast<float*>((reinterpret_cast<std::uintptr_t>(storage.data()) + 63) & ~std::uintptr_t{63});
  auto p = pggpm::nn::FrozenPolicy::from_record(data, aligned, need, &status);
  if (p) {
    std::vector<float> obs(static_cast<std::size_t>(p->observation_dim()), 0.5f),
        act(static_cast<std::size_t>(p->action_dim()));
    p->act(obs.data(), act.data());
  }
}
