// SPDX-License-Identifier: MIT
// One DDPG update against stable-baselines3's, recorded in data/reference/sb3_ddpg_update.csv
// (tools/peer/sb3_ddpg_pendulum.py record): SB3's initial networks and a batch of 64
// Pendulum transitions go into rl::DDPG<float>, which takes one update(); its four
// networks must then equal SB3's after its one train() step. This pins every detail of
// the update that the library defaults share with SB3: the critic's input (actions in
// [−1, 1]), the target, the mean-squared critic loss, the critic-then-actor order with
// the actor's gradient through the updated critic, Adam with PyTorch's bias correction
// and ε = 1e-8, and the soft target updates.

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "csv_fixture.hpp"

#include "pggpm/rl/ddpg.hpp"

namespace pggpm::rl {
namespace {

using Tensors = std::map<std::string, std::vector<float>>;

const Tensors& fixture() {
  static const Tensors tensors = [] {
    const test::CsvTable t("sb3_ddpg_update.csv");
    Tensors out;
    for (std::size_t r = 0; r < t.size(); ++r) {
      auto& v = out[t.text(r, "tensor")];
      if (t.u64(r, "index") != v.size()) throw std::runtime_error("sb3_ddpg_update.csv: rows out of order");
      v.push_back(t.f32(r, "value"));
    }
    return out;
  }();
  return tensors;
}

const std::vector<float>& tensor(const std::string& name) {
  const auto it = fixture().find(name);
  if (it == fixture().end()) throw std::runtime_error("sb3_ddpg_update.csv has no tensor " + name);
  return it->second;
}

// SB3's nn.Sequential numbers its Linear layers 0, 2, 4 (ReLUs between); W is out×in, row-major.
void load_network(nn::MLP<float>& net, const std::string& prefix) {
  for (int l = 0; l < net.num_layers(); ++l) {
    const std::string name = prefix + std::to_string(2 * l);
    const auto& w = tensor(name + ".weight");
    const auto& b = tensor(name + ".bias");
    auto W = net.weight(l);
    auto B = net.bias(l);
    ASSERT_EQ(static_cast<Eigen::Index>(w.size()), W.size()) << name;
    ASSERT_EQ(static_cast<Eigen::Index>(b.size()), B.size()) << name;
    for (Eigen::Index i = 0; i < W.rows(); ++i)
      for (Eigen::Index j = 0; j < W.cols(); ++j) W(i, j) = w[static_cast<std::size_t>(i * W.cols() + j)];
    for (Eigen::Index i = 0; i < B.size(); ++i) B[i] = b[static_cast<std::size_t>(i)];
  }
}

/// Largest |ours − SB3's| over a network's parameters.
double max_difference(nn::MLP<float>& net, const std::string& prefix) {
  nn::MLP<float> reference(net.shape(), 1);
  load_network(reference, prefix);
  return (net.parameters() - reference.parameters()).cwiseAbs().maxCoeff();
}

DDPGConfig sb3_config() {  // tools/peer/sb3_ddpg_pendulum.py's settings; everything else the defaults
  DDPGConfig c;
  c.actor_hidden = {16, 16};
  c.critic_hidden = {16, 16};
  c.batch_size = 64;
  c.actor_learning_rate = 1e-3;
  c.critic_learning_rate = 1e-3;
  c.tau = 0.02;
  c.gamma = 0.98;
  return c;
}

struct Sb3Case {
  Pcg64 rng{0};
  DDPG<float> agent;
  ReplayBatch<float> batch{3, 1, 64};
  explicit Sb3Case(const DDPGConfig& config)
      : agent(3, Eigen::VectorXd::Constant(1, -2), Eigen::VectorXd::Constant(1, 2), config, rng) {
    load_network(agent.actor(), "before.actor.");
    load_network(agent.critic(), "before.critic.");
    agent.target_actor().copy_parameters_from(agent.actor());  // SB3 starts its targets as copies
    agent.target_critic().copy_parameters_from(agent.critic());
    const auto &obs = tensor("batch.observations"), &next = tensor("batch.next_observations");
    const auto &act = tensor("batch.actions"), &rew = tensor("batch.rewards");
    for (Eigen::Index j = 0; j < 64; ++j) {
      for (Eigen::Index i = 0; i < 3; ++i) {
        batch.observations(i, j) = obs[static_cast<std::size_t>(3 * j + i)];
        batch.next_observations(i, j) = next[static_cast<std::size_t>(3 * j + i)];
      }
      batch.actions(0, j) = 2 * act[static_cast<std::size_t>(j)];  // SB3's [−1, 1] to newton-metres (exact)
      batch.rewards[j] = rew[static_cast<std::size_t>(j)];
      batch.terminated[j] = 0;
    }
  }
};

TEST(DDPGAgainstSB3, OneUpdateMatchesStableBaselines3) {
  Sb3Case run(sb3_config());
  const Eigen::VectorXf actor_before = run.agent.actor().parameters();
  run.agent.update(run.batch);
  // Adam's first step moves every parameter with a gradient by about the learning rate.
  EXPECT_GT((run.agent.actor().parameters() - actor_before).cwiseAbs().maxCoeff(), 5e-4);
  // float32 on both sides; the gradients' summation order differs (≈ 1e-7 relative).
  const double actor = max_difference(run.agent.actor(), "after.actor.");
  const double critic = max_difference(run.agent.critic(), "after.critic.");
  const double target_actor = max_difference(run.agent.target_actor(), "after.actor_target.");
  const double target_critic = max_difference(run.agent.target_critic(), "after.critic_target.");
  std::printf("max |ours - SB3| after one update: actor %.3g, critic %.3g, target actor %.3g, target critic %.3g\n",
              actor, critic, target_actor, target_critic);
  EXPECT_LT(actor, 2e-6);
  EXPECT_LT(critic, 2e-6);
  EXPECT_LT(target_actor, 2e-6);
  EXPECT_LT(target_critic, 2e-6);
}

TEST(DDPGAgainstSB3, TheCriticsActionInputMatters) {
  // With actions in newton-metres at the critic's input (the DDPG paper's and cleanrl's
  // choice), the same update is another update: the comparison above can fail.
  DDPGConfig c = sb3_config();
  c.normalized_critic_actions = false;
  Sb3Case run(c);
  run.agent.update(run.batch);
  EXPECT_GT(max_difference(run.agent.critic(), "after.critic."), 1e-4);
}

}  // namespace
}  // namespace pggpm::rl
