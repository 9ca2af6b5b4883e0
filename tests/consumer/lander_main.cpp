// SPDX-License-Identifier: MIT
// A downstream program using the Box2D environments (pggpm::box2d_envs): gymnasium's
// heuristic lands the lander from reset(0). Exits non-zero if anything is off.
#include <pggpm/envs/lunar_lander.hpp>

#include <cstdio>

int main() {
  pggpm::envs::LunarLander env;
  auto obs = env.reset(0);
  if (env.initial_force()[0] != 714.8085531751387) return 1;  // gymnasium's reset(seed=0)
  double total = 0.0;
  for (;;) {
    const auto r = env.step(pggpm::envs::LunarLander::heuristic(obs));
    total += r.reward;
    obs = r.observation;
    if (r.done()) break;
  }
  std::printf("pggpm lander consumer ok: heuristic return %.1f in %d steps\n", total, env.elapsed_steps());
  return total > 200.0 ? 0 : 2;
}
