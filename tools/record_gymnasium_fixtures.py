#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Records the golden fixtures that pggpm's gymnasium-exact C++ environments and Pcg64 are
tested against.

Reference: gymnasium 1.4.0 ``Pendulum-v1`` and ``MountainCarContinuous-v0`` (made with
``gymnasium.make``, so with their TimeLimit wrappers) and NumPy's ``SeedSequence`` /
``PCG64`` / ``Generator``, pinned in tools/requirements.txt. Usage, from the repository root:

    bash tools/setup.sh --python                                    # .venv with the pins
    .venv/bin/python tools/record_gymnasium_fixtures.py             # writes data/reference/
    .venv/bin/python tools/record_gymnasium_fixtures.py --check     # compares, writes nothing
    .venv/bin/python tools/record_gymnasium_fixtures.py --env mountain_car   # one environment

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
# Resets (every environment).
def state_fields(env, obs) -> str:
    """env.unwrapped.state (its float64 or float32 values, as float64 text) and the float32
    observation."""
    return ",".join([f64(x) for x in env.unwrapped.state] + [f32(x) for x in obs])


def record_resets(env_id: str, seeds, header: str) -> str:
    """For each seed a seeded reset (reset_index 0), then RESETS_PER_SEED - 1 unseeded ones."""
    out = io.StringIO()
    out.write(f"# gymnasium 1.4.0 {env_id} resets; see data/reference/README.md\n")
    out.write(f"seed,reset_index,{header}\n")
    env = gym.make(env_id)
    for seed in seeds:
        for k in range(RESETS_PER_SEED):
            obs, _ = env.reset(seed=seed) if k == 0 else env.reset()
            out.write(f"{seed},{k},{state_fields(env, obs)}\n")
    env.close()
    return out.getvalue()


def record_reset_options(env_id: str, keys: tuple[str, str], cases, header: str) -> str:
    """Seeded resets with options: each case is (seed, value of keys[0], value of keys[1]),
    None for an absent key (written as an empty field)."""
    out = io.StringIO()
    out.write(f"# gymnasium 1.4.0 {env_id} resets with options; see data/reference/README.md\n")
    out.write(f"seed,{keys[0]},{keys[1]},{header}\n")
    env = gym.make(env_id)
    for seed, *values in cases:
        options = {k: v for k, v in zip(keys, values) if v is not None}
        obs, _ = env.reset(seed=seed, options=options)
        texts = ["" if v is None else f64(v) for v in values]
        out.write(f"{seed},{texts[0]},{texts[1]},{state_fields(env, obs)}\n")
    env.close()
    return out.getvalue()


# --------------------------------------------------------------------------------------
# Pendulum resets.
PENDULUM_ID = "Pendulum-v1"
PENDULUM_STATE_HEADER = "theta,theta_dot,obs_cos,obs_sin,obs_theta_dot"
# x_init / y_init: the bounds of theta and theta_dot.
PENDULUM_OPTION_CASES = [
    (7, 0.5, None),
    (8, None, 8.0),
    (9, 1e-3, 1e-3),
    (10, 0.0, 0.0),
    (11, math.pi, 8.0),
    (12, 100.0, 20.0),
    (13, None, None),  # options present but empty: both defaults
]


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


def pendulum_episode_specs():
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


def summarise_pendulum(steps_csv: str) -> dict:
    rows = [line.split(",") for line in steps_csv.splitlines() if line and not line.startswith(("#", "episode"))]
    clipped = sum(1 for r in rows if r[1] != "0" and abs(float(r[5])) == 8.0)
    saturated = sum(1 for r in rows if r[1] != "0" and abs(float(r[2])) > 2.0)
    truncated = sum(1 for r in rows if r[10] == "1")
    return {"transitions": sum(1 for r in rows if r[1] != "0"), "velocity_clipped": clipped,
            "saturated_actions": saturated, "truncated_rows": truncated}


# --------------------------------------------------------------------------------------
# MountainCarContinuous-v0.
MC_ID = "MountainCarContinuous-v0"
MC_RESET_SEEDS = range(200)
MC_STATE_HEADER = "position,velocity,obs_position,obs_velocity"


# low / high: the bounds of the initial position.
MC_OPTION_CASES = [(7, -0.7, -0.5), (8, None, -0.55), (9, -1.2, None), (10, -0.3, -0.3), (11, -1.2, 0.6),
                   (12, 0.4, 0.5), (13, None, None)]  # the last: options present but empty (both defaults)


def mc_policy_pump(gain, noise):
    """Energy pumping: push along the velocity (right at rest), plus Gaussian noise; reaches
    the goal in about a hundred steps."""
    return lambda rng, t, s: round(float((gain if s[1] >= 0 else -gain) + noise * rng.normal()), 6)


def mc_episode_specs():
    """(kind, seed or None, options or None, initial state or None, policy, steps, dtype)."""
    uniform, constant, sequence = policy_uniform, policy_constant, policy_sequence
    f64t, f32t = np.float64, np.float32
    T = 999
    return [
        ("random", 0, None, None, uniform(-1.0, 1.0), T, f64t),
        ("random", 1, None, None, uniform(-1.0, 1.0), T, f64t),
        ("random", 2, None, None, uniform(-1.0, 1.0), T, f64t),
        ("random_continue", None, None, None, uniform(-1.0, 1.0), 200, f64t),
        ("random", 3, None, None, uniform(-1.0, 1.0), T, f32t),
        ("random", 4, None, None, uniform(-1.0, 1.0), T, f32t),
        ("out_of_bounds", 5, None, None, uniform(-3.0, 3.0), T, f64t),
        ("out_of_bounds", 6, None, None, uniform(-3.0, 3.0), T, f32t),
        ("out_of_bounds_sequence", 7, None, None,
         sequence([1.0, -1.0, 1.0000000000000002, -1.5, 1e30, -1e6, 0.0, 0.999999]), 400, f64t),
        ("out_of_bounds_sequence", 8, None, None, sequence([1.0, -1.0, 3e38, -2.0, 0.5, 0.0]), 400, f32t),
        ("pump", 20, None, None, mc_policy_pump(1.0, 0.0), T, f64t),
        ("pump", 21, None, None, mc_policy_pump(0.8, 0.3), T, f64t),
        ("pump", 22, None, None, mc_policy_pump(1.0, 0.5), T, f64t),
        ("pump", 23, None, None, mc_policy_pump(2.0, 0.5), T, f64t),
        ("pump", 24, None, None, mc_policy_pump(0.9, 0.2), T, f32t),
        ("pump", 25, None, None, mc_policy_pump(1.5, 1.0), T, f32t),
        ("pump_continue", None, None, None, mc_policy_pump(0.7, 0.2), T, f64t),
        ("pump_options", 26, {"low": -1.2, "high": -1.0}, None, mc_policy_pump(1.0, 0.1), T, f64t),
        ("options_near_goal", 27, {"low": 0.4, "high": 0.5}, None, constant(0.3), T, f64t),
        ("past_goal", 28, {"low": 0.44, "high": 0.45}, None, constant(1.0), 30, f64t),
        ("left_wall_from_state", 29, None, (-1.15, -0.06), constant(-1.0), 60, f64t),
        ("left_wall_from_state", 30, None, (-1.15, -0.06), constant(-1.0), 60, f32t),
        ("velocity_clip_from_state", 31, None, (-1.0, 0.068), constant(1.0), 40, f64t),
        ("velocity_clip_from_state", 32, None, (-0.5, -0.069), constant(-1.0), 40, f32t),
        ("velocity_clip_from_state", 33, None, (-1.0, 0.068), uniform(0.5, 1.0), 40, f64t),
        ("zero_force", 34, None, None, constant(0.0), T, f64t),
        ("past_time_limit", 35, None, None, uniform(-1.0, 1.0), T + 6, f64t),
    ]


def summarise_mc(steps_csv: str) -> dict:
    rows = [line.split(",") for line in steps_csv.splitlines() if line and not line.startswith(("#", "episode"))]
    moves = [r for r in rows if r[1] != "0"]
    left_wall = np.float32(-1.2)
    return {"transitions": len(moves),
            "terminated_rows": sum(1 for r in moves if r[8] == "1"),
            "truncated_rows": sum(1 for r in moves if r[9] == "1"),
            "out_of_bound_actions": sum(1 for r in moves if abs(float(r[2])) > 1.0),
            "left_wall_stops": sum(1 for r in moves if np.float32(r[6]) == left_wall and float(r[7]) == 0.0),
            "velocity_clipped": sum(1 for r in moves if abs(np.float32(r[7])) == np.float32(0.07))}


# --------------------------------------------------------------------------------------
# Episodes (every environment).
class EpisodeFormat:
    """How one environment's episodes are recorded and described."""

    def __init__(self, env_id, option_keys, set_columns, state_header, set_state_dtype, get_obs, rng_base,
                 param_column=None, steps_past_termination=()):
        self.env_id = env_id
        self.option_keys = option_keys          # the two reset-option keys
        self.set_columns = set_columns          # the two columns of a set state
        self.state_header = state_header        # state and observation columns
        self.set_state_dtype = set_state_dtype  # env.unwrapped.state's dtype when it is set
        self.get_obs = get_obs                  # the observation of a set state
        self.rng_base = rng_base                # the policies' generator: default_rng(rng_base + episode)
        self.param_column = param_column        # a constructor argument's column (Pendulum's g), or None
        self.steps_past_termination = steps_past_termination  # kinds that step on after termination


def record_episodes(fmt: EpisodeFormat, specs) -> tuple[str, str]:
    """Each spec: (kind, seed or None, options or None, initial state or None, policy, steps,
    action dtype, constructor argument or None). One environment object per constructor
    argument and action dtype, reused in order (seed None: reset() continues its stream).
    An episode stops at its first termination unless its kind steps past it; the index row
    holds the steps actually recorded."""
    index = io.StringIO()
    index.write(f"# gymnasium 1.4.0 {fmt.env_id} episodes, one row each; see data/reference/README.md\n")
    param_header = "" if fmt.param_column is None else f",{fmt.param_column}"
    index.write(f"episode,kind,seed,{','.join(fmt.option_keys)},{','.join(fmt.set_columns)},steps,action_dtype"
                f"{param_header}\n")
    steps = io.StringIO()
    steps.write(f"# gymnasium 1.4.0 {fmt.env_id} transitions; t=0 is the reset; see data/reference/README.md\n")
    steps.write(f"episode,t,action,reward,{fmt.state_header},terminated,truncated\n")
    envs = {}
    for ep, (kind, seed, options, init, policy, n, dtype, param) in enumerate(specs):
        key = (param, np.dtype(dtype).name if fmt.param_column is None else None)
        if key not in envs:
            envs[key] = gym.make(fmt.env_id) if param is None else gym.make(fmt.env_id, g=param)
        env = envs[key]
        rng = np.random.default_rng(fmt.rng_base + ep)
        obs, _ = env.reset(seed=seed, options=options)
        if init is not None:
            env.unwrapped.state = np.array(init, dtype=fmt.set_state_dtype)
            obs = fmt.get_obs(env)
        steps.write(f"{ep},0,nan,nan,{state_fields(env, obs)},0,0\n")
        recorded = 0
        for t in range(n):
            u = np.array([policy(rng, t, env.unwrapped.state)], dtype=dtype)
            obs, reward, terminated, truncated, _ = env.step(u)
            assert isinstance(reward, (float, np.floating))
            recorded += 1
            # The action is written as the double the C++ test feeds (exact for float32).
            steps.write(f"{ep},{t + 1},{f64(u[0])},{f64(reward)},{state_fields(env, obs)},"
                        f"{int(terminated)},{int(truncated)}\n")
            if terminated and kind not in fmt.steps_past_termination:
                break
        texts = ["" if options is None else f64(options[k]) for k in fmt.option_keys]
        texts += ["" if init is None else f64(v) for v in init or (None, None)]
        param_text = "" if fmt.param_column is None else f",{f64(param)}"
        index.write(f"{ep},{kind},{'' if seed is None else seed},{','.join(texts)},{recorded},"
                    f"{np.dtype(dtype).name}{param_text}\n")
    for env in envs.values():
        env.close()
    return index.getvalue(), steps.getvalue()


PENDULUM_EPISODES = EpisodeFormat(PENDULUM_ID, ("x_init", "y_init"), ("set_theta", "set_theta_dot"),
                                  PENDULUM_STATE_HEADER, np.float64, lambda env: env.unwrapped._get_obs(), 10_000,
                                  param_column="g")
MC_EPISODES = EpisodeFormat(MC_ID, ("low", "high"), ("set_position", "set_velocity"), MC_STATE_HEADER, np.float32,
                            lambda env: np.array(env.unwrapped.state, dtype=np.float32), 20_000,
                            steps_past_termination=("past_goal",))


# --------------------------------------------------------------------------------------
def pendulum_files() -> dict:
    index, steps = record_episodes(PENDULUM_EPISODES, pendulum_episode_specs())
    stats = summarise_pendulum(steps)
    assert stats["velocity_clipped"] >= 50, stats
    assert stats["saturated_actions"] >= 200, stats
    print("pendulum:", stats)
    return {
        "numpy_pcg64.csv": record_rng(),
        "pendulum_resets.csv": record_resets(PENDULUM_ID, RESET_SEEDS, PENDULUM_STATE_HEADER),
        "pendulum_reset_options.csv": record_reset_options(PENDULUM_ID, ("x_init", "y_init"), PENDULUM_OPTION_CASES,
                                                           PENDULUM_STATE_HEADER),
        "pendulum_episodes.csv": index,
        "pendulum_steps.csv": steps,
    }


def mountain_car_files() -> dict:
    index, steps = record_episodes(MC_EPISODES, [spec + (None,) for spec in mc_episode_specs()])
    stats = summarise_mc(steps)
    for key in ("terminated_rows", "truncated_rows", "out_of_bound_actions", "left_wall_stops", "velocity_clipped"):
        assert stats[key] >= 5, stats
    print("mountain_car:", stats)
    return {
        "mountain_car_resets.csv": record_resets(MC_ID, MC_RESET_SEEDS, MC_STATE_HEADER),
        "mountain_car_reset_options.csv": record_reset_options(MC_ID, ("low", "high"), MC_OPTION_CASES, MC_STATE_HEADER),
        "mountain_car_episodes.csv": index,
        "mountain_car_steps.csv": steps,
    }


RECORDERS = {"pendulum": pendulum_files, "mountain_car": mountain_car_files}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="compare with the committed files, write nothing")
    parser.add_argument("--env", choices=["all", *RECORDERS], default="all", help="which fixtures (default all)")
    args = parser.parse_args()
    check_versions()

    files = {}
    for name, recorder in RECORDERS.items():
        if args.env in ("all", name):
            files.update(recorder())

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
    if differs:
        sys.exit(f"differs from the committed fixtures: {differs}")


if __name__ == "__main__":
    main()
