#pragma once
// Measured configurations. The struct defaults (DDPGConfig, TrainingConfig,
// GPAccelerationConfig) are each field's named source — the DDPG paper, SB3, rl-zoo —
// and make plain DDPG learn Pendulum-v1 with 400-300 networks (issue 4). A preset is a
// whole LoopConfig tuned and measured for one job, with every departure from those
// defaults listed and the measurement that chose it.

#include "pggpm/rl/training_loop.hpp"

namespace pggpm::rl {

/// PGGPM against DDPG on Pendulum-v1: train_pendulum's default comparison, and the
/// settings to start from for PGGPM on a small continuous-control task. One agent
/// configuration serves both algorithms (set `algorithm`), so the comparison stays fair
/// by construction. Departures from the defaults, measured with train_pendulum over
/// seeds 0–9 (12 episodes, 10 updates per real step once the model exists; the closing
/// note of issue 5 has the commands):
///   * 128-128 networks: about 10× cheaper per update than 400-300, and enough for
///     Pendulum; batch 64, the DDPG paper's minibatch and the paper's N.
///   * tau 0.02 (default 0.005): with ten updates per real step the targets lagged.
///     PGGPM median episodes to −200: 6.0 → 5.0; DDPG (one update per step) 29 → 22.5.
///   * critic learning rate 3e-3 (default 1e-3): faster critic, less stable alone.
///   * actor weight decay 1e-3 (default 0): keeps the tanh output out of saturation,
///     where the actor's gradient vanishes and it stays pinned at full torque.
///   * branches from s' (start_from_next): imagined steps from the states the real
///     transition reached, one step beyond the real data.
///   Together: median 4.5 on seeds 0–9 (10 of 10 reach −200, evaluation −145 ± 4 after
///   12 episodes) and 4.0 on the held-out seeds 10–19 (9 of 10 within 12 episodes). The
///   default train_pendulum run (30 episodes): PGGPM 4.5 [3.0, 5.8], final −143.6 ± 3.0;
///   DDPG 14.5 [9.2, 15.8]; DDPG at PGGPM's 10 updates per step 5.0 [4.0, 6.8].
inline LoopConfig pendulum_comparison_config() {
  LoopConfig c;
  c.agent.actor_hidden = {128, 128};
  c.agent.critic_hidden = {128, 128};
  c.agent.batch_size = 64;
  c.agent.tau = 0.02;
  c.agent.critic_learning_rate = 3e-3;
  c.agent.actor_weight_decay = 1e-3;
  c.acceleration.start_from_next = true;
  return c;
}

}  // namespace pggpm::rl
