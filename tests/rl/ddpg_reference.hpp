// SPDX-License-Identifier: MIT
#pragma once
// The DDPG tests' shared kit: a small agent configuration, a random batch, and an
// independent forward pass of the agent's networks in plain loops (the reference the
// agent's batched code is checked against).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "pggpm/core/rng.hpp"
#include "pggpm/rl/ddpg.hpp"
#include "pggpm/rl/replay_buffer.hpp"

namespace pggpm::rl::ddpg_reference {

using Vd = Eigen::VectorXd;

inline DDPGConfig small_config(bool normalized_critic_actions = true) {
  DDPGConfig c;
  c.normalized_critic_actions = normalized_critic_actions;
  c.actor_hidden = {8, 6};
  c.critic_hidden = {7, 5};
  c.batch_size = 6;
  c.final_layer_init = -1;  // fan-in everywhere: larger outputs, every path matters
  c.gamma = 0.9;
  c.tau = 0.1;
  return c;
}

inline ReplayBatch<double> random_batch(Pcg64& rng, int s, int a, int n, double low, double high) {
  ReplayBatch<double> b(s, a, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < s; ++i) {
      b.observations(i, j) = rng.uniform(-1, 1);
      b.next_observations(i, j) = rng.uniform(-1, 1);
    }
    for (int i = 0; i < a; ++i) b.actions(i, j) = rng.uniform(low, high);
    b.rewards[j] = rng.uniform(-2, 0);
    b.terminated[j] = j % 3 == 0 ? 1.0 : 0.0;
  }
  return b;
}

// Independent forward of the whole agent in plain loops.
inline double mlp_forward(const nn::MLP<double>& net, const Vd& x, int out = 0) {
  Vd a = x;
  for (int l = 0; l < net.num_layers(); ++l) {
    const auto W = net.weight(l);
    const auto b = net.bias(l);
    Vd z = W * a + b;
    for (Eigen::Index i = 0; i < z.size(); ++i) {
      const nn::Activation act = net.layer(l).activation();
      if (act == nn::Activation::kReLU) z[i] = std::max(z[i], 0.0);
      if (act == nn::Activation::kTanh) z[i] = std::tanh(z[i]);
    }
    a = z;
  }
  return a[out];
}
inline Vd policy(const DDPG<double>& agent, const nn::MLP<double>& actor, const Vd& s) {
  Vd a(agent.action_dim());
  for (int i = 0; i < a.size(); ++i) {
    const double c = (agent.action_high()[i] + agent.action_low()[i]) / 2;
    const double h = (agent.action_high()[i] - agent.action_low()[i]) / 2;
    a[i] = c + h * mlp_forward(actor, s, i);
  }
  return a;
}
// The critic's action input: the action mapped to [−1, 1] or as it is (the config's choice).
inline double q_value(const DDPG<double>& agent, const nn::MLP<double>& critic, const Vd& s, const Vd& a) {
  Vd u = a;
  if (agent.config().normalized_critic_actions)
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      const double c = (agent.action_high()[i] + agent.action_low()[i]) / 2;
      const double h = (agent.action_high()[i] - agent.action_low()[i]) / 2;
      u[i] = (a[i] - c) / h;
    }
  Vd x(s.size() + a.size());
  x << s, u;
  return mlp_forward(critic, x);
}

}  // namespace pggpm::rl::ddpg_reference
