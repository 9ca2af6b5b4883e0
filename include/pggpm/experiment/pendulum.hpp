// SPDX-License-Identifier: MIT
#pragma once
// The pendulum's extra evaluation in an experiment: the return of the deterministic policy
// from the hanging start θ = π, θ̇ = 0 (PILCO's and Black-DROPS's protocol), one 200-step
// episode, which fills the eval_hanging column (experiment::Environment::fixed_start_return)
// of train_pendulum's and pggpm.train's runs on Pendulum-v1.

#include "pggpm/envs/pendulum.hpp"
#include "pggpm/rl/ddpg.hpp"
#include "pggpm/rl/training_loop.hpp"

namespace pggpm::experiment {

inline double hanging_return(rl::DDPG<float>& agent) {
  envs::Pendulum env;
  env.set_state(envs::Pendulum::kDefaultThetaBound, 0.0);
  return rl::policy_return(env, agent, env.observation());
}

}  // namespace pggpm::experiment
