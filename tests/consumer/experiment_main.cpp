// SPDX-License-Identifier: MIT
// A downstream program on the experiment layer (component "experiment"): one short DDPG
// run on the pendulum into a run directory. Exits non-zero if anything is off.
#include <pggpm/envs/pendulum.hpp>
#include <pggpm/experiment/run.hpp>

#include <cstdio>

int main() {
  pggpm::experiment::Spec spec;
  spec.env = "pendulum";
  spec.loop.agent.actor_hidden = {8};
  spec.loop.agent.critic_hidden = {8};
  spec.loop.agent.batch_size = 8;
  spec.loop.training.warmup_steps = 50;
  spec.loop.training.eval_episodes = 1;
  spec.algo = "ddpg";
  spec.seeds = "0";
  spec.episodes = 1;
  pggpm::experiment::Options options;
  options.out = "consumer_experiment_out";
  options.overwrite = true;
  const auto result = pggpm::experiment::run<pggpm::envs::Pendulum>(spec, options);
  if (!result.ok() || result.rows.size() != 1 || result.rows[0].env_steps != 200) {
    std::fprintf(stderr, "the experiment run did not give one 200-step episode\n");
    return 1;
  }
  return 0;
}
