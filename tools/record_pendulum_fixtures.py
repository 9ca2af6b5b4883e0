#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Records the golden fixtures that pggpm's C++ Pendulum and Pcg64 are tested against.

Reference: gymnasium 1.4.0 ``Pendulum-v1`` (made with ``gymnasium.make``, so with the
TimeLimit wrapper) and NumPy's ``SeedSequence`` / ``PCG64`` / ``Generator``, pinned in
tools/requirements.txt. Usage, from the repository root:

    python3 -m venv .venv && .venv/bin/pip install -r tools/requirements.txt
    .venv/bin/python tools/record_pendulum_fixtures.py            # writes data/reference/
    .venv/bin/python tools/record_pendulum_fixtures.py --check    # compares, writes nothing

The output is deterministic: running it twice gives byte-identical files. Every float
is written with ``repr`` (the shortest string that round-trips), so ``strtod`` in C++
recovers the exact double; float32 observations are written as the shortest float32
string (``repr(np.float32)``), so ``strtof`` recovers the exact float. Integers above
2**53 (PCG64 words) are written in hexadecimal. Columns are documented in
data/reference/README.md.
"""

from __future__ import annotations

import argparse
import io
import math
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

EXPECTED_VERSIONS = {"gymnasium": "1.4.0", "numpy": "2.3.4"}
ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "data" / "reference"

RNG_SEEDS = [0, 1, 42, 2**32 + 5, 2**63, 2**64 - 1, 123]
RNG_DRAWS = 20
RESET_SEEDS = range(100)
RESETS_PER_SEED = 3  # one seeded reset, then two unseeded resets continuing the stream


def f64(x) -> str:
    """Shortest round-trip text of a float64 (``nan`` for NaN)."""
    x = float(x)
    if math.isnan(x):
        return "nan"
    return repr(x)


def f32(x) -> str:
    """Shortest round-trip text of a float32 value (NumPy's str of a float32 scalar)."""
    v = np.float32(x)
    text = str(v)
    assert np.float32(text) == v or (np.isnan(v) and text == "nan"), text
    return text


def check_versions() -> None:
    found = {"gymnasium": gym.__version__, "numpy": np.__version__}
    if found != EXPECTED_VERSIONS:
        sys.exit(f"pinned versions {EXPECTED_VERSIONS} required, found {found} (see tools/requirements.txt)")


# --------------------------------------------------------------------------------------
# NumPy RNG golden values.
def record_rng() -> str:
    out = io.StringIO()
    out.write("# numpy SeedSequence/PCG64/Generator golden values; see data/reference/README.md\n")
    out.write("seed,field,index,value\n")
    for seed in RNG_SEEDS:
        ss = np.random.SeedSequence(seed)
        for i, w in enumerate(ss.pool):
            out.write(f"{seed:#x},pool_u32,{i},{int(w):#010x}\n")
        for i, w in enumerate(ss.generate_state(4, np.uint64)):
            out.write(f"{seed:#x},generate_state_u64,{i},{int(w):#018x}\n")
        bg = np.random.PCG64(np.random.SeedSequence(seed))
        st = bg.state["state"]
        out.write(f"{seed:#x},pcg_state_u128,0,{st['state']:#034x}\n")
        out.write(f"{seed:#x},pcg_inc_u128,0,{st['inc']:#034x}\n")
        for i, w in enumerate(bg.random_raw(RNG_DRAWS)):
            out.write(f"{seed:#x},next_u64,{i},{int(w):#018x}\n")
        gen = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
        for i in range(5):
            out.write(f"{seed:#x},next_double,{i},{f64(gen.random())}\n")
        gen = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
        for i in range(5):
            out.write(f"{seed:#x},uniform_m3_7,{i},{f64(gen.uniform(-3.0, 7.0))}\n")
    return out.getvalue()


# --------------------------------------------------------------------------------------
# Pendulum resets.
def record_resets() -> str:
    out = io.StringIO()
    out.write("# gymnasium 1.4.0 Pendulum-v1 resets; see data/reference/README.md\n")
    out.write("seed,reset_index,theta,theta_dot,obs_cos,obs_sin,obs_theta_dot\n")
    env = gym.make("Pendulum-v1")
    for seed in RESET_SEEDS:
        for k in range(RESETS_PER_SEED):
            obs, _ = env.reset(seed=seed) if k == 0 else env.reset()
            th, thdot = env.unwrapped.state
            out.write(f"{seed},{k},{f64(th)},{f64(thdot)},{f32(obs[0])},{f32(obs[1])},{f32(obs[2])}\n")
    env.close()
    return out.getvalue()


def record_reset_options() -> str:
    """Resets with gymnasium's x_init / y_init options (bounds of theta and theta_dot)."""
    cases = [
        (7, 0.5, None),
        (8, None, 8.0),
        (9, 1e-3, 1e-3),
        (10, 0.0, 0.0),
        (11, math.pi, 8.0),
        (12, 100.0, 20.0),
        (13, None, None),  # options present but empty: both defaults
    ]
    out = io.StringIO()
    out.write("# gymnasium 1.4.0 Pendulum-v1 resets with options; see data/reference/README.md\n")
    out.write("seed,x_init,y_init,theta,theta_dot,obs_cos,obs_sin,obs_theta_dot\n")
    env = gym.make("Pendulum-v1")
    for seed, x, y in cases:
        options = {}
        if x is not None:
            options["x_init"] = x
        if y is not None:
            options["y_init"] = y
        obs, _ = env.reset(seed=seed, options=options)
        th, thdot = env.unwrapped.state
        xs = "" if x is None else f64(x)
        ys = "" if y is None else f64(y)
        out.write(f"{seed},{xs},{ys},{f64(th)},{f64(thdot)},{f32(obs[0])},{f32(obs[1])},{f32(obs[2])}\n")
    env.close()
    return out.getvalue()


# --------------------------------------------------------------------------------------
# Pendulum episodes.
#
# Each episode: (kind, seed or None, options or None, initial state or None, policy,
# steps, action dtype). seed None means reset() without a seed, continuing the stream
# of the previous episode (the episodes are replayed in order on one environment).
# An initial state replaces the reset state (env.unwrapped.state = ...), as the C++
# set_state does. A policy maps (rng, step, state) -> action value (a Python float).
def policy_uniform(lo, hi):
    return lambda rng, t, s: round(float(rng.uniform(lo, hi)), 6)


def policy_constant(u):
    return lambda rng, t, s: u


def policy_pump(gain):
    # Energy pumping: torque along the velocity, so the pendulum spins up to the clip.
    return lambda rng, t, s: gain if s[1] >= 0 else -gain


def policy_sequence(values):
    return lambda rng, t, s: values[t % len(values)]


def episode_specs():
    specs = []
    for i, seed in enumerate([0, 1, 2, 3, 5, 8, 13, 21, 34, 55]):
        specs.append(("random", seed, None, None, policy_uniform(-2.0, 2.0), 200, np.float64))
    specs.append(("random_continue", None, None, None, policy_uniform(-2.0, 2.0), 60, np.float64))
    specs.append(("random_continue", None, None, None, policy_uniform(-2.0, 2.0), 60, np.float64))
    specs.append(("saturated_uniform", 100, None, None, policy_uniform(-10.0, 10.0), 200, np.float64))
    specs.append(("saturated_uniform", 101, None, None, policy_uniform(-3.0, 3.0), 100, np.float64))
    specs.append(("saturated_constant", 102, None, None, policy_constant(5.0), 100, np.float64))
    specs.append(("saturated_constant", 103, None, None, policy_constant(-1e6), 100, np.float64))
    specs.append(("saturated_sequence", 104, None, None, policy_sequence([2.0, -2.0, 0.5, 3.0, -3.0, 1e30, -2.5]),
                  100, np.float64))
    specs.append(("velocity_clip_pump", 200, None, None, policy_pump(2.0), 200, np.float64))
    specs.append(("velocity_clip_pump", 201, None, None, policy_pump(-7.0), 200, np.float64))
    specs.append(("velocity_clip_options", 202, {"x_init": 0.3, "y_init": 8.0}, None, policy_constant(2.0), 200,
                  np.float64))
    specs.append(("velocity_clip_from_state", 203, None, (math.pi / 2, 7.9), policy_constant(2.0), 100, np.float64))
    specs.append(("from_state_top", 204, None, (math.pi, 0.0), policy_sequence([2.0, -2.0, 0.5, 3.0, -3.0]), 100,
                  np.float64))
    specs.append(("from_state_unwrapped", 205, None, (-40.0, -7.5), policy_uniform(-2.0, 2.0), 100, np.float64))
    specs.append(("zero_torque", 300, None, None, policy_constant(0.0), 200, np.float64))
    specs.append(("options_narrow", 301, {"x_init": 0.1, "y_init": 0.05}, None, policy_uniform(-0.5, 0.5), 100,
                  np.float64))
    specs.append(("past_time_limit", 302, None, None, policy_uniform(-2.0, 2.0), 205, np.float64))
    # gymnasium's own action dtype: float32 actions change NumPy's arithmetic (NEP 50),
    # so these are replayed at a looser tolerance (README).
    specs.append(("float32_actions", 400, None, None, policy_uniform(-2.5, 2.5), 100, np.float32))
    specs.append(("float32_actions", 401, None, None, policy_pump(2.0), 150, np.float32))
    specs = [spec + (10.0,) for spec in specs]
    # gymnasium's one constructor argument, g (own environment objects).
    specs.append(("gravity", 500, None, None, policy_uniform(-2.0, 2.0), 200, np.float64, 9.81))
    specs.append(("gravity", 501, None, None, policy_pump(2.0), 120, np.float64, 3.7))
    return specs


def record_episodes() -> tuple[str, str]:
    index = io.StringIO()
    index.write("# gymnasium 1.4.0 Pendulum-v1 episodes, one row each; see data/reference/README.md\n")
    index.write("episode,kind,seed,x_init,y_init,set_theta,set_theta_dot,steps,action_dtype,g\n")
    steps = io.StringIO()
    steps.write("# gymnasium 1.4.0 Pendulum-v1 transitions; t=0 is the reset; see data/reference/README.md\n")
    steps.write("episode,t,action,reward,theta,theta_dot,obs_cos,obs_sin,obs_theta_dot,terminated,truncated\n")
    envs = {}
    for ep, (kind, seed, options, init, policy, n, dtype, g) in enumerate(episode_specs()):
        if g not in envs:
            envs[g] = gym.make("Pendulum-v1", g=g)
        env = envs[g]
        rng = np.random.default_rng(10_000 + ep)
        obs, _ = env.reset(seed=seed, options=options)
        if init is not None:
            env.unwrapped.state = np.array(init, dtype=np.float64)
            obs = env.unwrapped._get_obs()
        x = "" if options is None else f64(options["x_init"])
        y = "" if options is None else f64(options["y_init"])
        sth = "" if init is None else f64(init[0])
        sthd = "" if init is None else f64(init[1])
        index.write(f"{ep},{kind},{'' if seed is None else seed},{x},{y},{sth},{sthd},{n},{np.dtype(dtype).name},{f64(g)}\n")
        th, thdot = env.unwrapped.state
        steps.write(f"{ep},0,nan,nan,{f64(th)},{f64(thdot)},{f32(obs[0])},{f32(obs[1])},{f32(obs[2])},0,0\n")
        for t in range(n):
            u = np.array([policy(rng, t, env.unwrapped.state)], dtype=dtype)
            obs, reward, terminated, truncated, _ = env.step(u)
            assert isinstance(reward, (float, np.floating))
            th, thdot = env.unwrapped.state
            # The action is written as the double the C++ test feeds (exact for float32).
            steps.write(f"{ep},{t + 1},{f64(u[0])},{f64(reward)},{f64(th)},{f64(thdot)},"
                        f"{f32(obs[0])},{f32(obs[1])},{f32(obs[2])},{int(terminated)},{int(truncated)}\n")
    for env in envs.values():
        env.close()
    return index.getvalue(), steps.getvalue()


def summarise(steps_csv: str) -> dict:
    rows = [line.split(",") for line in steps_csv.splitlines() if line and not line.startswith(("#", "episode"))]
    clipped = sum(1 for r in rows if r[1] != "0" and abs(float(r[5])) == 8.0)
    saturated = sum(1 for r in rows if r[1] != "0" and abs(float(r[2])) > 2.0)
    truncated = sum(1 for r in rows if r[10] == "1")
    return {"transitions": sum(1 for r in rows if r[1] != "0"), "velocity_clipped": clipped,
            "saturated_actions": saturated, "truncated_rows": truncated}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="compare with the committed files, write nothing")
    args = parser.parse_args()
    check_versions()

    index, steps = record_episodes()
    files = {
        "numpy_pcg64.csv": record_rng(),
        "pendulum_resets.csv": record_resets(),
        "pendulum_reset_options.csv": record_reset_options(),
        "pendulum_episodes.csv": index,
        "pendulum_steps.csv": steps,
    }
    stats = summarise(steps)
    assert stats["velocity_clipped"] >= 50, stats
    assert stats["saturated_actions"] >= 200, stats

    OUT.mkdir(parents=True, exist_ok=True)
    differs = []
    for name, text in files.items():
        path = OUT / name
        if args.check:
            if not path.exists() or path.read_text() != text:
                differs.append(name)
        else:
            path.write_text(text)
        print(f"{name}: {len(text.encode())} bytes")
    print(stats)
    if differs:
        sys.exit(f"differs from the committed fixtures: {differs}")


if __name__ == "__main__":
    main()
