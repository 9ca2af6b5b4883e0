#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Times gymnasium 1.4.0's step and reset for comparison with pggpm's benchmarks run at
the same time (the machine is noisy: compare figures taken together; both are CPU times,
which a loaded machine inflates less than wall time):

  --env lunar_lander   LunarLander(continuous=True) on box2d 2.3.10, against
                       build/<dir>/bench/bench_lunar_lander;
  --env mountain_car   Continuous_MountainCarEnv (MountainCarContinuous-v0), against
                       build/<dir>/bench/bench_mountain_car;
  --env pendulum       PendulumEnv (Pendulum-v1), against build/<dir>/bench/bench_pendulum.

Prints the median over 5 repetitions of:
  step         one unwrapped env.step with uniform random actions (resets not timed), for
               mountain_car also with float64 actions (its benchmark's two cases);
  world.Step   (lunar_lander) Box2D's own world.Step(1/50, 180, 60) inside those steps;
  reset        one seeded env.reset(seed=...) on the unwrapped environment.
Usage: .venv/bin/python tools/time_gymnasium.py --env mountain_car   (tools/requirements.txt)
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

STEPS = 20000
RESETS = 2000
REPETITIONS = 5


def make(env_name: str):
    """The unwrapped environment and its action bound."""
    if env_name == "lunar_lander":
        from gymnasium.envs.box2d.lunar_lander import LunarLander
        return LunarLander(continuous=True), 1.0, 2
    if env_name == "mountain_car":
        from gymnasium.envs.classic_control.continuous_mountain_car import Continuous_MountainCarEnv
        return Continuous_MountainCarEnv(), 1.5, 1
    from gymnasium.envs.classic_control.pendulum import PendulumEnv
    return PendulumEnv(), 2.0, 1


def time_steps(env, bound: float, dim: int, dtype, actions: np.random.Generator, max_steps: int,
               world_step: bool) -> tuple[float, float]:
    """Mean CPU seconds per step (and, for Box2D, per world.Step inside it)."""
    world_time = 0.0
    env.reset(seed=0)
    seed, elapsed, total = 0, 0, 0.0
    for _ in range(STEPS):
        action = actions.uniform(-bound, bound, size=dim).astype(dtype)
        if world_step:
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
        if world_step:
            world.Step = step
        elapsed += 1
        if terminated or truncated or elapsed >= max_steps:
            seed += 1
            elapsed = 0
            env.reset(seed=seed)
    return total / STEPS, world_time / STEPS


def time_resets(env) -> float:
    t0 = time.process_time()
    for seed in range(RESETS):
        env.reset(seed=seed)
    return (time.process_time() - t0) / RESETS


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", choices=["lunar_lander", "mountain_car", "pendulum"], required=True)
    args = parser.parse_args()
    env, bound, dim = make(args.env)
    # The registered TimeLimits (the unwrapped environments have none).
    max_steps = {"lunar_lander": 1000, "mountain_car": 999, "pendulum": 200}[args.env]
    dtypes = [np.float32, np.float64] if args.env == "mountain_car" else [np.float32]
    actions = np.random.default_rng(1)
    steps = {np.dtype(d).name: [] for d in dtypes}
    worlds, resets = [], []
    for _ in range(REPETITIONS):
        for d in dtypes:
            s, w = time_steps(env, bound, dim, d, actions, max_steps, args.env == "lunar_lander")
            steps[np.dtype(d).name].append(s)
            if args.env == "lunar_lander":
                worlds.append(w)
        resets.append(time_resets(env))
    for name, values in steps.items():
        print(f"gymnasium step ({name + ' actions)':16} median {statistics.median(values) * 1e6:8.2f} us")
    if worlds:
        print(f"  of which world.Step          median {statistics.median(worlds) * 1e6:8.2f} us")
    print(f"gymnasium reset(seed)          median {statistics.median(resets) * 1e6:8.2f} us")


if __name__ == "__main__":
    main()
