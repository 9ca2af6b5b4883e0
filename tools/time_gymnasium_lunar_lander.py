#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Times gymnasium 1.4.0 LunarLander(continuous=True) on box2d 2.3.10, for comparison with
build/<dir>/bench/bench_lunar_lander run at the same time (the machine is noisy: compare
figures taken together; both are CPU times, which a loaded machine inflates less than
wall time). Prints the median over 5 repetitions of:
  step         one unwrapped env.step with uniform random actions (resets not timed);
  world.Step   Box2D's own world.Step(1/50, 180, 60) inside those steps;
  reset        one seeded env.reset(seed=...) on the unwrapped environment.
Usage: .venv/bin/python tools/time_gymnasium_lunar_lander.py   (tools/requirements.txt)
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from gymnasium.envs.box2d.lunar_lander import LunarLander

STEPS = 20000
RESETS = 2000


def time_steps(env: LunarLander, actions: np.random.Generator) -> tuple[float, float]:
    world_time = 0.0
    env.reset(seed=0)
    seed = 0
    total = 0.0
    for _ in range(STEPS):
        action = actions.uniform(-1.0, 1.0, size=2).astype(np.float32)
        world = env.world
        step = world.Step

        def timed_step(*args, _step=step):
            nonlocal world_time
            t = time.process_time()
            _step(*args)
            world_time += time.process_time() - t

        world.Step = timed_step
        t0 = time.process_time()
        _, _, terminated, truncated, _ = env.step(action)
        total += time.process_time() - t0
        world.Step = step
        if terminated or truncated:
            seed += 1
            env.reset(seed=seed)
    return total / STEPS, world_time / STEPS


def time_resets(env: LunarLander) -> float:
    t0 = time.process_time()
    for seed in range(RESETS):
        env.reset(seed=seed)
    return (time.process_time() - t0) / RESETS


def main() -> None:
    env = LunarLander(continuous=True)
    actions = np.random.default_rng(1)
    steps, worlds, resets = [], [], []
    for _ in range(5):
        s, w = time_steps(env, actions)
        steps.append(s)
        worlds.append(w)
        resets.append(time_resets(env))
    print(f"gymnasium step        median {statistics.median(steps) * 1e6:8.2f} us")
    print(f"  of which world.Step median {statistics.median(worlds) * 1e6:8.2f} us")
    print(f"gymnasium reset(seed) median {statistics.median(resets) * 1e6:8.2f} us")


if __name__ == "__main__":
    main()
