// SPDX-License-Identifier: MIT
// train_pendulum --env pendulum (the default): Pendulum-v1, with the hanging start's return.
#include "train_on.hpp"

#include "pggpm/envs/pendulum.hpp"
#include "pggpm/rl/training_loop.hpp"

namespace pggpm::apps::train_pendulum {

double hanging_return(rl::DDPG<float>& agent) {
  envs::Pendulum env;
  env.set_state(envs::Pendulum::kDefaultThetaBound, 0.0);
  return rl::policy_return(env, agent, env.observation());
}

int train_pendulum_env(Settings& s, experiment::Options o, bool plot, const Registered& reg) {
  return train_on<envs::Pendulum>(s, std::move(o), plot, reg);
}

}  // namespace pggpm::apps::train_pendulum
