#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Records the fixtures that pggpm's C++ LunarLander (continuous) is tested against.

Reference: gymnasium 1.4.0 ``LunarLander(continuous=True)`` on the ``box2d`` 2.3.10
wheel (Box2D 2.3), as pinned in tools/requirements.txt. Usage, from the repository root:

    python3 -m venv .venv && .venv/bin/pip install -r tools/requirements.txt
    .venv/bin/python tools/record_lunar_lander_fixtures.py           # writes data/reference/
    .venv/bin/python tools/record_lunar_lander_fixtures.py --check   # compares, writes nothing

It writes three files (columns in data/reference/README.md):
  lunar_lander_resets.csv        seeds 0-199: the generator's draws inside reset (12 terrain
                                 heights, the initial force, the first dispersion pair), the
                                 terrain Box2D was given and the reset observation;
  lunar_lander_trajectories.csv  whole episodes with their actions (random and heuristic
                                 policies, seeds 0-4), observations, rewards, flags and the
                                 lander's Box2D state after every step;
  lunar_lander_heuristic.csv     the return, length and ending of gymnasium's heuristic
                                 controller on seeds 0-99 (with the 1000-step TimeLimit).

The draws are read from the environment itself: its ``np_random`` is wrapped so that
every ``uniform`` call it makes is recorded in the order it makes them. The output is
deterministic (byte-identical on every run); floats are written with ``repr``, float32
values as NumPy's shortest float32 text.
"""

from __future__ import annotations

import argparse
import io
import math
import sys
from pathlib import Path

import Box2D
import gymnasium as gym
import numpy as np
from gymnasium.envs.box2d.lunar_lander import LunarLander, heuristic

EXPECTED_VERSIONS = {"gymnasium": "1.4.0", "numpy": "2.3.4", "Box2D": "2.3.10"}
ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "data" / "reference"

RESET_SEEDS = range(200)
TRAJECTORY_SEEDS = range(5)
HEURISTIC_SEEDS = range(100)
MAX_EPISODE_STEPS = 1000


def f64(x) -> str:
    """Shortest round-trip text of a float64."""
    return repr(float(x))


def f32(x) -> str:
    """Shortest round-trip text of a float32 value."""
    v = np.float32(x)
    text = str(v)
    assert np.float32(text) == v, text
    return text


def check_versions() -> None:
    found = {"gymnasium": gym.__version__, "numpy": np.__version__, "Box2D": Box2D.__version__}
    if found != EXPECTED_VERSIONS:
        sys.exit(f"pinned versions {EXPECTED_VERSIONS} required, found {found} (see tools/requirements.txt)")


class _RecordingGenerator:
    """Forwards to a numpy Generator, appending every uniform() result to `log`."""

    def __init__(self, generator: np.random.Generator, log: list[float]):
        self._generator = generator
        self._log = log

    def uniform(self, *args, **kwargs):
        values = self._generator.uniform(*args, **kwargs)
        self._log.extend(float(v) for v in np.atleast_1d(values))
        return values

    def __getattr__(self, name):
        raise AttributeError(f"LunarLander used np_random.{name}, which the recorder does not log")


class RecordedLander(LunarLander):
    """gymnasium's LunarLander whose generator draws are logged in `draws`."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.draws: list[float] = []

    @property
    def np_random(self):
        return _RecordingGenerator(super().np_random, self.draws)

    @np_random.setter
    def np_random(self, value):
        gym.Env.np_random.fset(self, value)


def make_recorded() -> gym.Env:
    # The same wrappers gymnasium.make adds that matter here: the 1000-step TimeLimit.
    return gym.wrappers.TimeLimit(RecordedLander(continuous=True), MAX_EPISODE_STEPS)


def terrain_heights(env: LunarLander) -> list[float]:
    """The 11 terrain vertex heights Box2D was given (float32), from the moon's edges."""
    edges = [f.shape.vertices for f in env.moon.fixtures[1:]]
    assert len(edges) == 10
    return [e[0][1] for e in edges] + [edges[-1][1][1]]


def body_state(env: LunarLander) -> list[str]:
    lander = env.lander
    return [
        f64(lander.position[0]), f64(lander.position[1]),
        f64(lander.linearVelocity[0]), f64(lander.linearVelocity[1]),
        f64(lander.angle), f64(lander.angularVelocity),
        str(int(lander.awake)), str(int(env.game_over)),
        str(int(env.legs[0].ground_contact)), str(int(env.legs[1].ground_contact)),
    ]


def new_table(comments: list[str], columns: list[str]) -> io.StringIO:
    """A CSV text buffer holding the '#' comment lines and the header line."""
    out = io.StringIO()
    for line in comments:
        out.write(f"# {line}\n")
    out.write(",".join(columns) + "\n")
    return out


def record_resets() -> str:
    out = new_table(
        ["gymnasium 1.4.0 LunarLander(continuous=True), box2d 2.3.10: env.reset(seed=seed).",
         "draw_h0..h11: the 12 terrain heights U(0, H/2) as drawn; force_x, force_y: U(-1000, 1000);",
         "disp0, disp1: the first step's U(-1, 1) draws (before /30); terrain_y0..10: the edge",
         "vertex heights Box2D holds (float32); obs0..7: the reset observation (float32)."],
        ["seed"] + [f"draw_h{i}" for i in range(12)] + ["force_x", "force_y", "disp0", "disp1"]
        + [f"terrain_y{i}" for i in range(11)] + [f"obs{i}" for i in range(8)])
    env = make_recorded()
    for seed in RESET_SEEDS:
        lander = env.unwrapped
        lander.draws.clear()
        obs, _ = env.reset(seed=seed)
        assert len(lander.draws) == 16, len(lander.draws)
        row = [str(seed)] + [f64(v) for v in lander.draws] + [f64(v) for v in terrain_heights(lander)]
        row += [f32(v) for v in obs]
        out.write(",".join(row) + "\n")
    return out.getvalue()


def record_trajectories() -> str:
    out = new_table(
        ["gymnasium 1.4.0 LunarLander(continuous=True) + TimeLimit(1000), box2d 2.3.10.",
         "One row per reset (step 0, action and reward nan) and per env.step(action). policy random:",
         "U(-1, 1)^2 actions from np.random.default_rng(10000 + seed), rounded to float32;",
         "heuristic: gymnasium's heuristic(env, obs). obs0..7 float32; reward float64; then the",
         "lander after the step: position, velocity, angle, angular velocity (Box2D floats),",
         "awake, game_over, the legs' ground_contact."],
        ["policy", "seed", "step", "a0", "a1"] + [f"obs{i}" for i in range(8)]
        + ["reward", "terminated", "truncated", "x", "y", "vx", "vy", "angle", "omega",
           "awake", "game_over", "contact_left", "contact_right"])
    env = make_recorded()
    for policy in ("random", "heuristic"):
        for seed in TRAJECTORY_SEEDS:
            obs, _ = env.reset(seed=seed)
            lander = env.unwrapped
            row = [policy, str(seed), "0", "nan", "nan"] + [f32(v) for v in obs] + ["nan", "0", "0"]
            out.write(",".join(row + body_state(lander)) + "\n")
            actions = np.random.default_rng(10000 + seed)
            step = 0
            while True:
                if policy == "random":
                    action = actions.uniform(-1.0, 1.0, size=2).astype(np.float32)
                else:
                    action = np.asarray(heuristic(lander, obs), dtype=np.float32)
                obs, reward, terminated, truncated, _ = env.step(action)
                step += 1
                row = [policy, str(seed), str(step), f32(action[0]), f32(action[1])]
                row += [f32(v) for v in obs] + [f64(reward), str(int(terminated)), str(int(truncated))]
                out.write(",".join(row + body_state(lander)) + "\n")
                if terminated or truncated:
                    break
    return out.getvalue()


def record_heuristic() -> str:
    out = new_table(
        ["gymnasium 1.4.0 make('LunarLander-v3', continuous=True), box2d 2.3.10: gymnasium's",
         "heuristic(env, obs) from env.reset(seed=seed) to termination or truncation.",
         "return: the sum of the rewards (float64); final_reward: the last one."],
        ["seed", "return", "length", "terminated", "truncated", "final_reward"])
    env = gym.make("LunarLander-v3", continuous=True)
    for seed in HEURISTIC_SEEDS:
        obs, _ = env.reset(seed=seed)
        total, length = 0.0, 0
        while True:
            obs, reward, terminated, truncated, _ = env.step(heuristic(env, obs))
            total += reward
            length += 1
            if terminated or truncated:
                break
        out.write(f"{seed},{f64(total)},{length},{int(terminated)},{int(truncated)},{f64(reward)}\n")
    return out.getvalue()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="re-record and compare with the files; write nothing")
    args = parser.parse_args()
    check_versions()
    files = {
        "lunar_lander_resets.csv": record_resets(),
        "lunar_lander_trajectories.csv": record_trajectories(),
        "lunar_lander_heuristic.csv": record_heuristic(),
    }
    status = 0
    for name, text in files.items():
        path = OUT / name
        if args.check:
            same = path.exists() and path.read_text() == text
            print(f"{name}: {'identical' if same else 'DIFFERS'}")
            status |= 0 if same else 1
        else:
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT)} ({text.count(chr(10))} lines)")
    return status


if __name__ == "__main__":
    sys.exit(main())
