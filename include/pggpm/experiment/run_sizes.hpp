// SPDX-License-Identifier: MIT
#pragma once
// The bounds on every size an experiment configures and the memory they make one run
// allocate (MemoryBudget, size_limits.hpp), checked before anything is allocated:
// replay buffers, the networks (with their targets, gradients and Adam moments; the
// actor is exported as an nn::FrozenPolicy, so at most its layers and widths), the
// minibatch, the GPs and the model's buffers, the CSV rows; then the total for the runs
// that train at the same time against the machine's memory. Errors are
// std::invalid_argument naming the field and the memory it would need.

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "pggpm/experiment/run_spec.hpp"
#include "pggpm/experiment/size_limits.hpp"
#include "pggpm/nn/frozen_policy.hpp"

namespace pggpm::experiment {

/// Checks `spec` for environment `Env`, `runs` runs on `jobs` threads, against
/// `memory_limit` bytes (`limit_name` says what they are), by default what this process
/// can use (usable_memory_bytes(): the memory available now and the address-space limit).
template <class Env>
MemoryBudget check_sizes(const Spec& spec, std::size_t runs, unsigned jobs, double memory_limit = -1,
                         std::string limit_name = "this machine's memory") {
  if (memory_limit < 0) memory_limit = usable_memory_bytes(&limit_name);
  constexpr double S = Env::kObservationDim, A = Env::kActionDim;
  constexpr double f = sizeof(float), d = sizeof(double);
  const rl::LoopConfig& c = spec.loop;
  const bool model = uses_model(spec);
  MemoryBudget m;
  const double transition_bytes = (2 * S + A + 2) * f;  // s, a, r, s', terminated
  m.check("replay_capacity", static_cast<double>(c.training.replay_capacity), 1e9,
          static_cast<double>(c.training.replay_capacity) * transition_bytes, "the real replay buffer");
  m.check("imaginary_capacity", static_cast<double>(c.augmentation.imaginary_capacity), 1e9,
          model ? static_cast<double>(c.augmentation.imaginary_capacity) * transition_bytes : 0,
          "the imaginary replay buffer");
  // Networks: parameters of the net, its target, its gradient and two Adam moments.
  const auto check_widths = [&](const char* field, const std::vector<int>& hidden, std::size_t max_layers,
                                double inputs, double outputs) {
    if (hidden.size() > max_layers)
      throw std::invalid_argument(std::string(field) + " has " + std::to_string(hidden.size()) + " layers, at most " +
                                  std::to_string(max_layers));
    double parameters = 0, widths = 0, previous = inputs;
    for (int h : hidden) {
      m.check(field, h, nn::FrozenPolicy::kMaxWidth, previous * h * f * 5, "one layer's weights");
      parameters += (previous + 1) * h;
      widths += h;
      previous = h;
    }
    parameters += (previous + 1) * outputs;
    m.check(field, 0, 0, parameters * f * 5, "the network, its target, gradient and optimiser state");
    return widths;
  };
  const double actor_widths =
      check_widths("actor_hidden", c.agent.actor_hidden, nn::FrozenPolicy::kMaxLayers - 1, S, A);
  const double critic_widths = check_widths("critic_hidden", c.agent.critic_hidden, 64, S + A, 1);
  const double batch = c.agent.batch_size;
  m.check("batch_size", batch, 1e6, batch * ((actor_widths + critic_widths) * 4 * 3 + 4 * transition_bytes) * f,
          "the minibatch and the networks' activations");
  if (model) {
    // A GP of budget b keeps about three (b + 1)² matrices (covariance, factor, scratch).
    const auto gp = [&](const char* field, Eigen::Index budget) {
      const double b = static_cast<double>(budget) + 1;
      m.check(field, static_cast<double>(budget), 100000, 3 * b * b * d, "its GP's matrices");
    };
    gp("transition_budget", c.model.transition.budget);
    gp("reward_budget", c.model.reward.budget);
    m.check("model_buffer_size", static_cast<double>(c.augmentation.model_buffer_size), 1e7,
            static_cast<double>(c.augmentation.model_buffer_size) * (2 * S + A + 1) * d * 2,
            "the model's transition buffer");
    const double branches = c.augmentation.rollout_batch;
    const double budget = static_cast<double>(std::max(c.model.transition.budget, c.model.reward.budget));
    m.check("rollout_batch", branches, 1e7, branches * (budget + 8 * (S + A)) * d * 2,
            "one rollout batch's predictions");
    m.check("horizon", c.augmentation.rollout.horizon, 1e6, 0, "rollouts");
  }
  const double episodes = static_cast<double>(spec.episodes);
  m.check("episodes", episodes, 1e8, episodes * 256.0, "the run's CSV rows");
  m.check("eval_episodes", c.training.eval_episodes, 1e7, c.training.eval_episodes * d, "evaluation returns");
  m.check_total(static_cast<double>(std::min<std::size_t>(runs, jobs)), memory_limit, limit_name);
  return m;
}

}  // namespace pggpm::experiment
